// TipRefiner (tip_refiner.hpp): known tensions -> tip -> recovered tip, bounds, the three redundancy objectives,
// unreachable goals against a brute-force search, bad input. All on the default limb in water (gravity on).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_inverse/tip_refiner.hpp"

using namespace kt_inverse;
using Eigen::Vector3d;
using Eigen::Vector4d;

namespace {

const kt_cosserat_sim::LimbModel kModel{};
const kt_cosserat_sim::SolverOptions kSolver{};

// The tip of `T` from a solver of its own (not the refiner's), so the check does not trust the refiner's bookkeeping.
Vector3d modelTip(const Vector4d& T) {
  auto solver = kt_cosserat_sim::makeForwardSolver(kModel, kSolver);
  const kt_cosserat_sim::RodSolution rod = solver->solve(T);
  EXPECT_TRUE(rod.converged) << rod.message;
  return rod.tipPosition();
}

RefinerOptions withRedundancy(const std::string& name) {
  RefinerOptions o;
  EXPECT_FALSE(parseRedundancy(name, o).has_value());
  return o;
}

// The reached tip, checked independently: within the tip tolerance (1e-6 m, 100 times tighter than the 0.01 mm
// target), the tensions in the box.
void expectReached(const RefineResult& r, const Vector3d& goal, const RefinerOptions& o) {
  EXPECT_EQ(r.status, RefineStatus::kReached) << r.message;
  EXPECT_TRUE(r.reachable);
  EXPECT_LE(r.distance, o.tip_tolerance);
  EXPECT_LE((modelTip(r.tensions) - goal).norm(), o.tip_tolerance + 1e-8);
  EXPECT_GE(r.tensions.minCoeff(), 0.0);
  EXPECT_LE(r.tensions.maxCoeff(), kModel.max_tension);
}

}  // namespace

TEST(TipRefiner, RecoversKnownTensionsWithOneSlackTendonPerPair) {
  RefinerOptions o;  // min_tension
  TipRefiner refiner(kModel, kSolver, o);
  // Tensions without co-contraction: the least-tension solution is unique and is these tensions.
  const std::vector<Vector4d> known = {Vector4d(3, 0, 0, 2), Vector4d(0, 5, 0, 0), Vector4d(8, 0, 0, 7),
                                       Vector4d(0, 2.5, 6, 0), Vector4d(0.2, 0, 0, 0.1)};
  for (const Vector4d& T : known) {
    const Vector3d goal = modelTip(T);
    // A guess as a learned model gives it: every tendon pulled by about 5 N.
    const RefineResult r = refiner.refine(goal, T + Vector4d(4.6, 5.3, 5.1, 4.8));
    expectReached(r, goal, o);
    EXPECT_LE((r.tensions - T).lpNorm<Eigen::Infinity>(), 1e-3) << r.tensions.transpose();
    EXPECT_EQ(std::min(r.tensions(0), r.tensions(2)), 0.0) << r.tensions.transpose();
    EXPECT_EQ(std::min(r.tensions(1), r.tensions(3)), 0.0) << r.tensions.transpose();
  }
}

TEST(TipRefiner, ReachesGoalsOfCoContractedTensionsWithLessTension) {
  RefinerOptions o;
  TipRefiner refiner(kModel, kSolver, o);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> tension(0.0, kModel.max_tension), noise(-0.5, 0.5);
  double total = 0.0, total_known = 0.0;
  for (int k = 0; k < 12; ++k) {
    const Vector4d T(tension(rng), tension(rng), tension(rng), tension(rng));
    const Vector3d goal = modelTip(T);
    const Vector4d guess = T + Vector4d(noise(rng), noise(rng), noise(rng), noise(rng));
    const RefineResult r = refiner.refine(goal, guess);
    expectReached(r, goal, o);
    total += r.tensions.sum();
    total_known += T.sum();
  }
  // The goals' own tensions reach them too; the least-tension answers pull less in all.
  EXPECT_LT(total, 0.8 * total_known);
}

TEST(TipRefiner, BoundsStayActiveAndTheGuessIsClamped) {
  RefinerOptions o;
  TipRefiner refiner(kModel, kSolver, o);
  const Vector4d T(kModel.max_tension, 0, 0, kModel.max_tension);  // the corner of the box
  const Vector3d goal = modelTip(T);
  const RefineResult r = refiner.refine(goal, Vector4d(14, -3, 2, 25));  // outside the box
  expectReached(r, goal, o);
  EXPECT_NEAR(r.tensions(0), kModel.max_tension, 1e-3);
  EXPECT_NEAR(r.tensions(3), kModel.max_tension, 1e-3);
  EXPECT_LE(r.tensions.maxCoeff(), kModel.max_tension);
}

TEST(TipRefiner, MinChangeStaysClosestToThePreviousCommand) {
  const RefinerOptions o = withRedundancy("min_change");
  TipRefiner refiner(kModel, kSolver, o);
  const Vector4d T(4, 1, 2, 3);  // co-contracted: the previous command reaches the goal itself
  const Vector3d goal = modelTip(T);
  const RefineResult same = refiner.refine(goal, Vector4d(5, 5, 5, 5), T);
  expectReached(same, goal, o);
  EXPECT_LE((same.tensions - T).norm(), 0.05) << same.tensions.transpose();

  // A previous command that does not reach the goal: the answer is at least as close to it as the goal's own
  // tensions, and closer than the least-tension answer.
  const Vector4d previous = T + Vector4d(1.5, 1.5, 1.5, 1.5);
  const RefineResult r = refiner.refine(goal, T, previous);
  expectReached(r, goal, o);
  EXPECT_LE((r.tensions - previous).norm(), (T - previous).norm() + 1e-3);
  TipRefiner least(kModel, kSolver, RefinerOptions{});
  const RefineResult minimal = least.refine(goal, T, previous);
  EXPECT_LT((r.tensions - previous).norm(), (minimal.tensions - previous).norm());
}

TEST(TipRefiner, PretensionHoldsTheSlackTendonOfEachPair) {
  const RefinerOptions o = withRedundancy("pretension=2");
  EXPECT_EQ(o.redundancy, Redundancy::kPretension);
  EXPECT_EQ(o.pretension, 2.0);
  TipRefiner refiner(kModel, kSolver, o);
  const Vector4d T(5, 2, 2, 3.5);  // pair minima 2 and 2
  const Vector3d goal = modelTip(T);
  const RefineResult r = refiner.refine(goal, Vector4d(0, 0, 0, 0));
  expectReached(r, goal, o);
  EXPECT_NEAR(std::min(r.tensions(0), r.tensions(2)), 2.0, 0.05) << r.tensions.transpose();
  EXPECT_NEAR(std::min(r.tensions(1), r.tensions(3)), 2.0, 0.05) << r.tensions.transpose();
  EXPECT_LE((r.tensions - T).lpNorm<Eigen::Infinity>(), 0.05);
}

namespace {

// The distance from `goal` to the tips of a dense grid of tensions: the pair differences d_k = T_a - T_b over
// [-max, max]^2 without co-contraction (the co-contractions move the tip by at most ~0.1 mm, measured below), first
// every 0.5 N, then every 0.01 N within 0.3 N of the best coarse points (the 2 best of separate neighbourhoods,
// against local minima). The grid's tips are reachable, so this is an upper bound of the true distance; the fine
// step (neighbouring tips at most about 1.5 mm apart) bounds how far above it is.
double bruteForceDistance(const Vector3d& goal) {
  auto solver = kt_cosserat_sim::makeForwardSolver(kModel, kSolver);
  const double max = kModel.max_tension;
  const auto tensions = [](double d1, double d2) {
    return Vector4d(std::max(d1, 0.0), std::max(d2, 0.0), std::max(-d1, 0.0), std::max(-d2, 0.0));
  };
  const auto distance = [&](double d1, double d2) {
    const kt_cosserat_sim::RodSolution rod = solver->solve(tensions(d1, d2));
    return rod.converged ? (rod.tipPosition() - goal).norm() : std::numeric_limits<double>::infinity();
  };
  struct Point {
    double value, d1, d2;
  };
  std::vector<Point> coarse;
  const double coarse_step = 0.5;
  for (double d1 = -max; d1 <= max + 1e-9; d1 += coarse_step)
    for (double d2 = -max; d2 <= max + 1e-9; d2 += coarse_step) coarse.push_back({distance(d1, d2), d1, d2});
  std::sort(coarse.begin(), coarse.end(), [](const Point& a, const Point& b) { return a.value < b.value; });
  std::vector<Point> seeds;
  for (const Point& p : coarse) {
    bool separate = true;
    for (const Point& s : seeds) separate = separate && std::hypot(p.d1 - s.d1, p.d2 - s.d2) > 1.0;
    if (separate) seeds.push_back(p);
    if (seeds.size() == 2) break;
  }
  double best = coarse.front().value;
  const double fine_step = 0.01, radius = 0.3;
  for (const Point& s : seeds)
    for (double d1 = std::max(-max, s.d1 - radius); d1 <= std::min(max, s.d1 + radius) + 1e-9; d1 += fine_step)
      for (double d2 = std::max(-max, s.d2 - radius); d2 <= std::min(max, s.d2 + radius) + 1e-9; d2 += fine_step)
        best = std::min(best, distance(std::clamp(d1, -max, max), std::clamp(d2, -max, max)));
  return best;
}

}  // namespace

TEST(TipRefiner, CoContractionMovesTheTipByLessThanATenthOfAMillimetre) {
  // The premise of bruteForceDistance's grid: the reachable set is the grid's surface within this thickness.
  for (const Vector4d& T : {Vector4d(3, 0, 0, 2), Vector4d(0, 6, 0, 0), Vector4d(0, 0, 4, 4)}) {
    const Vector3d tip = modelTip(T);
    for (int pair = 0; pair < 2; ++pair) {
      // The most co-contraction the box allows on this pair, its difference unchanged.
      const double c = kModel.max_tension - std::max(T(pair), T(pair + 2));
      Vector4d co = T;
      co(pair) += c;
      co(pair + 2) += c;
      EXPECT_LT((modelTip(co) - tip).norm(), 1e-4) << co.transpose();
    }
  }
}

TEST(TipRefiner, UnreachableGoalsGetTheNearestReachableTip) {
  RefinerOptions o;
  TipRefiner refiner(kModel, kSolver, o);
  // Near the base (the example), beyond the bend of the largest tension, and off the surface of tips.
  const Vector3d bent = modelTip(Vector4d(kModel.max_tension, 0, 0, 0));
  const Vector3d mid_a = modelTip(Vector4d(2, 0, 0, 3)), mid_b = modelTip(Vector4d(2.02, 0, 0, 3)),
                 mid_c = modelTip(Vector4d(2, 0, 0, 3.02));
  const Vector3d normal = (mid_b - mid_a).cross(mid_c - mid_a).normalized();
  const std::vector<Vector3d> goals = {Vector3d(0.3, 0, 0), bent + 0.03 * Vector3d(0, 1, 1).normalized(),
                                       mid_a + 0.005 * normal, mid_a - 0.02 * normal};
  for (const Vector3d& goal : goals) {
    const RefineResult r = refiner.refine(goal, Vector4d(5, 5, 5, 5));
    EXPECT_EQ(r.status, RefineStatus::kNearest) << goal.transpose() << ": " << r.message;
    EXPECT_FALSE(r.reachable);
    EXPECT_NEAR(r.distance, (modelTip(r.tensions) - goal).norm(), 1e-8);
    const double brute = bruteForceDistance(goal);
    // Not farther than a reachable grid point (0.5 mm); not nearer than the true distance allows (the grid's
    // spacing and the shell's thickness).
    EXPECT_LE(r.distance, brute + 5e-4) << goal.transpose();
    EXPECT_GE(r.distance, brute - 1e-3) << goal.transpose();
  }
}

TEST(TipRefiner, RejectsBadInputWithAClearMessage) {
  TipRefiner refiner(kModel, kSolver, RefinerOptions{});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto message = [&](const Vector3d& goal, const Vector4d& T0, const Vector4d& prev) -> std::string {
    try {
      refiner.refine(goal, T0, prev);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message(Vector3d(nan, 0, 0.3), Vector4d::Zero(), Vector4d::Zero()).find("goal"), std::string::npos);
  EXPECT_NE(message(Vector3d(0.5, 0, 0), Vector4d(1, nan, 0, 0), Vector4d::Zero()).find("initial tensions"),
            std::string::npos);
  EXPECT_NE(message(Vector3d(0.5, 0, 0), Vector4d::Zero(), Vector4d(0, 0, INFINITY, 0)).find("previous"),
            std::string::npos);
  EXPECT_THROW(refiner.tip(Vector4d(-1, 0, 0, 0)), std::invalid_argument);

  RefinerOptions o;
  o.pretension = kModel.max_tension + 1.0;
  o.redundancy = Redundancy::kPretension;
  EXPECT_THROW(TipRefiner(kModel, kSolver, o), std::invalid_argument);
  o = RefinerOptions{};
  o.tip_tolerance = 0.0;
  EXPECT_THROW(TipRefiner(kModel, kSolver, o), std::invalid_argument);
  o = RefinerOptions{};
  o.reach_tolerance = 0.5 * o.tip_tolerance;
  EXPECT_THROW(TipRefiner(kModel, kSolver, o), std::invalid_argument);
  o = RefinerOptions{};
  o.max_iterations = 0;
  EXPECT_THROW(TipRefiner(kModel, kSolver, o), std::invalid_argument);
  kt_cosserat_sim::LimbModel no_tension = kModel;
  no_tension.max_tension = 0.0;
  try {
    TipRefiner bad(no_tension, kSolver, RefinerOptions{});
    ADD_FAILURE() << "a zero tension limit was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tension"), std::string::npos) << e.what();
  }

  RefinerOptions parsed;
  EXPECT_TRUE(parseRedundancy("max_tension", parsed).has_value());
  EXPECT_TRUE(parseRedundancy("pretension=", parsed).has_value());
  EXPECT_TRUE(parseRedundancy("pretension=2x", parsed).has_value());
  EXPECT_TRUE(parseRedundancy("pretension=nan", parsed).has_value());
  EXPECT_EQ(parsed.redundancy, Redundancy::kMinTension);  // unchanged by the errors
  EXPECT_FALSE(parseRedundancy("pretension", parsed).has_value());
  EXPECT_EQ(parsed.pretension, 0.0);
  EXPECT_EQ(redundancyName(parsed), "pretension=0");
}
