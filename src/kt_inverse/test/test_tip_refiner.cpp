// TipRefiner (tip_refiner.hpp): known tensions -> tip -> recovered tip, bounds, the three redundancy objectives,
// unreachable goals against a brute-force search, bad input. All on the default limb in water (gravity on).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_inverse/tip_refiner.hpp"

using namespace kt_inverse;
using Eigen::Vector2d;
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
  // Near the base (exact_ik.md's example), beyond the bend of the largest tension, and off the surface of tips.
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

// A goal 0.02 mm off the reachable set, on the side away from the co-contractions' shell: within the default reach
// tolerance (0.05 mm, the model's accuracy) it is reachable and reached, at its distance; with a reach tolerance of
// 1 um it is unreachable, with the same nearest tip and distance.
TEST(TipRefiner, AGoalWithinTheReachToleranceIsReachedAtItsDistance) {
  const Vector4d T(2, 0, 0, 3);
  const Vector3d tip = modelTip(T), along_b = modelTip(Vector4d(2.02, 0, 0, 3)),
                 along_c = modelTip(Vector4d(2, 0, 0, 3.02));
  Vector3d normal = (along_b - tip).cross(along_c - tip).normalized();
  // The co-contractions move the tip to one side of the surface without co-contraction: the goal lies on the other.
  if ((modelTip(T + Vector4d(3, 3, 3, 3)) - tip).dot(normal) > 0.0) normal = -normal;
  const double offset = 2e-5;
  const Vector3d goal = tip + offset * normal;
  const Vector4d guess(5, 5, 5, 5);

  const RefinerOptions defaults;
  EXPECT_EQ(defaults.reach_tolerance, 5e-5);
  const RefineResult reached = TipRefiner(kModel, kSolver, defaults).refine(goal, guess);
  EXPECT_EQ(reached.status, RefineStatus::kReached) << reached.message;
  EXPECT_TRUE(reached.reachable);
  EXPECT_NEAR(reached.distance, (modelTip(reached.tensions) - goal).norm(), 1e-8);
  EXPECT_NEAR(reached.distance, offset, 2e-6);  // the nearest tip, not merely one within the tolerance

  RefinerOptions strict;
  strict.reach_tolerance = 1e-6;
  const RefineResult unreachable = TipRefiner(kModel, kSolver, strict).refine(goal, guess);
  EXPECT_EQ(unreachable.status, RefineStatus::kNearest) << unreachable.message;
  EXPECT_FALSE(unreachable.reachable);
  EXPECT_NEAR(unreachable.distance, (modelTip(unreachable.tensions) - goal).norm(), 1e-8);
  EXPECT_NEAR(unreachable.distance, offset, 2e-6);

  // A reach tolerance of 0 still counts a goal reached within tip_tolerance (converged).
  RefinerOptions none;
  none.reach_tolerance = 0.0;
  expectReached(TipRefiner(kModel, kSolver, none).refine(tip, guess), tip, none);
  EXPECT_TRUE(withinReach(none, none.tip_tolerance));
  EXPECT_FALSE(withinReach(none, 2.0 * none.tip_tolerance));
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
  for (const double reach : {-1e-6, kMaxReachTolerance * 1.01, std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity()}) {
    o = RefinerOptions{};
    o.reach_tolerance = reach;
    ASSERT_TRUE(validate(o, kModel.max_tension).has_value()) << reach;
    EXPECT_NE(validate(o, kModel.max_tension)->find("reach_tolerance"), std::string::npos);
    EXPECT_THROW(TipRefiner(kModel, kSolver, o), std::invalid_argument);
  }
  for (const double reach : {0.0, 0.5 * o.tip_tolerance, kMaxReachTolerance}) {
    o = RefinerOptions{};
    o.reach_tolerance = reach;
    EXPECT_FALSE(validate(o, kModel.max_tension).has_value()) << reach;
  }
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

// Without friction the refinement is the one from before the friction state was added (at 89db120): the same tensions
// and tips bit for bit, after the same work, on a sequence of goals of one refiner (its warm start carried) for
// min_tension and min_change, and on an unreachable goal (the restarts); a friction state passed changes nothing.
TEST(TipRefiner, WithoutFrictionTheResultsAreThoseOfBeforeBitForBit) {
  struct Expected {
    int iterations, solves;
    Vector4d tensions;
    Vector3d tip;
  };
  const Vector4d known[] = {Vector4d(3, 0, 0, 2), Vector4d(1.5, 4, 2.5, 0.5), Vector4d(0, 2.5, 6, 0)};
  const Vector4d guesses[] = {Vector4d(2.5, 0.5, 0.2, 2.4), Vector4d(1, 3, 2, 1), Vector4d(0.5, 2, 5, 0.5)};
  const Expected min_tension[] = {
      {5, 8, Vector4d(0x1.80000c25e589p+1, 0x0p+0, 0x0p+0, 0x1.00000c1eefb03p+1),
       Vector3d(0x1.3bf2b73b9206cp-2, 0x1.c9a8e97bf78f2p-3, -0x1.311c4f8eb7999p-3)},
      {12, 21, Vector4d(0x0p+0, 0x1.07bd545a496e3p+2, 0x1.fffb784fb243fp-1, 0x1.3de9420577255p-1),
       Vector3d(0x1.386f845534384p-2, -0x1.2d43d1bd3cecp-4, 0x1.079abab1bf082p-2)},
      {27, 39, Vector4d(0x0p+0, 0x1.400042fae251fp+1, 0x1.80004ece49f13p+2, 0x0p+0),
       Vector3d(0x1.ad2aa14248d4fp-3, -0x1.4faf82ac9c67cp-3, 0x1.17c07002bfdb6p-4)}};
  const Expected min_change[] = {
      {13, 23, Vector4d(0x1.80000262285dp+1, 0x1.bdcb0d9f83601p-17, 0x1.12e9e64338f0fp-22, 0x1.000070917de77p+1),
       Vector3d(0x1.3bf2c4165f421p-2, 0x1.c9a8f0422eac6p-3, -0x1.311c5063952ccp-3)},
      {12, 28, Vector4d(0x1.20d4726112b14p+0, 0x1.01e3ed416b02ep+2, 0x1.1069f217cad76p+1, 0x1.0f1f1fc2a1132p-1),
       Vector3d(0x1.386f89da70606p-2, -0x1.2d43d9616638fp-4, 0x1.079abb8edc615p-2)},
      {29, 48, Vector4d(0x1.20d4726112b14p+0, 0x1.83c6a5083d28cp+1, 0x1.c8350e9b41ccfp+2, 0x1.0f1f1fc2a1132p-1),
       Vector3d(0x1.ad2989ebbb87ep-3, -0x1.4faea3ff9a1adp-3, 0x1.17bfb3d00590fp-4)}};
  const auto expectSame = [](const RefineResult& r, const Expected& e) {
    EXPECT_EQ(r.status, RefineStatus::kReached) << r.message;
    EXPECT_EQ(r.iterations, e.iterations);
    EXPECT_EQ(r.solves, e.solves);
    EXPECT_EQ(r.direction_passes, 1);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(r.tensions(i), e.tensions(i)) << "tendon " << i + 1;
    for (int i = 0; i < 3; ++i) EXPECT_EQ(r.tip(i), e.tip(i)) << "axis " << i;
  };
  // Not the rest state: without friction it must not matter.
  kt_cosserat_sim::FrictionState state;
  state.sliding[1] = kt_cosserat_sim::TendonSliding::kReleased;
  state.base_tensions = Vector4d(2, 7, 1, 0);
  auto goals = kt_cosserat_sim::makeForwardSolver(kModel, kSolver);
  for (const char* name : {"min_tension", "min_change"}) {
    TipRefiner refiner(kModel, kSolver, withRedundancy(name));
    Vector4d previous(1, 1, 1, 1);
    for (int i = 0; i < 3; ++i) {
      const Vector3d goal = goals->solve(known[i]).tipPosition();
      const RefineResult r =
          refiner.refine(goal, guesses[i], previous, i == 1 ? state : kt_cosserat_sim::FrictionState{});
      SCOPED_TRACE(std::string(name) + " goal " + std::to_string(i));
      expectSame(r, (std::string(name) == "min_tension" ? min_tension : min_change)[i]);
      const kt_cosserat_sim::FrictionState next =
          kt_cosserat_sim::nextFrictionState(i == 1 ? state : kt_cosserat_sim::FrictionState{}, r.tensions);
      EXPECT_EQ(r.friction_state.base_tensions, next.base_tensions);
      EXPECT_TRUE(r.friction_state.sliding == next.sliding);
      previous = r.tensions;
    }
  }
  TipRefiner far(kModel, kSolver, RefinerOptions{});
  const RefineResult r = far.refine(Vector3d(0.3, 0, 0), Vector4d(5, 5, 5, 5), Vector4d(5, 5, 5, 5), state);
  EXPECT_EQ(r.status, RefineStatus::kNearest);
  EXPECT_EQ(r.iterations, 128);
  EXPECT_EQ(r.solves, 313);
  EXPECT_EQ(r.tensions, Vector4d(0x1.63528864f460fp+2, 0x0p+0, 0x0p+0, 0x1.6361bdd4685fp+1));
  EXPECT_EQ(r.tip, Vector3d(0x1.af4d5aed0c715p-3, 0x1.43171d6a55b11p-3, -0x1.43284f836a096p-4));
}

namespace {

kt_cosserat_sim::LimbModel withFriction(double mu) {
  kt_cosserat_sim::LimbModel model = kModel;
  model.tendon_friction = mu;
  return model;
}

// The friction state after commanding `tendon1` (N) in order to tendon 1 from rest, the others slack.
kt_cosserat_sim::FrictionState historyOfTendon1(const kt_cosserat_sim::LimbModel& model,
                                                const std::vector<double>& tendon1) {
  auto solver = kt_cosserat_sim::makeForwardSolver(model, kSolver);
  for (double T : tendon1) EXPECT_TRUE(solver->solve(Vector4d(T, 0, 0, 0)).converged);
  return solver->frictionState();
}

// The tip of T applied from `state`, by a solver of its own.
Vector3d tipFrom(const kt_cosserat_sim::LimbModel& model, const kt_cosserat_sim::FrictionState& state,
                 const Vector4d& T) {
  auto solver = kt_cosserat_sim::makeForwardSolver(model, kSolver);
  solver->setFrictionState(state);
  const kt_cosserat_sim::RodSolution rod = solver->solve(T);
  EXPECT_TRUE(rod.converged) << rod.message;
  return rod.tipPosition();
}

}  // namespace

// mu = 0.2. History A: tendon 1 pulled up to 6 N; history B: pulled to 9 N and released down to 6 N (its distal part
// sticks at the tensions of 9 N, tendon_friction.hpp). The tip of (4, 0.5, 0, 0) N commanded after A is reached from
// both histories with different tensions (after B tendon 1 must be released less and tendon 3 pulled against the
// stuck part), each answer reaching the goal from its own state to tip_tolerance, checked by an independent solver.
// The tip of (5, 0.5, 0, 0) N commanded after B is reached from B and lies out of reach from A (centimetres), where
// the nearest tip is reported. The friction state reported is the one the answer's solve leaves.
TEST(TipRefinerFriction, TheAnswerDependsOnTheHistoryAndReachesTheGoalFromItsOwnState) {
  const kt_cosserat_sim::LimbModel model = withFriction(0.2);
  const kt_cosserat_sim::FrictionState A = historyOfTendon1(model, {1, 2, 3, 4, 5, 6});
  const kt_cosserat_sim::FrictionState B = historyOfTendon1(model, {1, 3, 5, 7, 9, 7, 6});
  ASSERT_EQ(A.sliding[0], kt_cosserat_sim::TendonSliding::kPulled);
  ASSERT_EQ(B.sliding[0], kt_cosserat_sim::TendonSliding::kReleased);
  const RefinerOptions o;
  TipRefiner refiner(model, kSolver, o);
  const auto check = [&](const kt_cosserat_sim::FrictionState& state, const Vector3d& goal) {
    // Started from the state's own tensions (a walk's previous command) as the guess.
    const RefineResult r = refiner.refine(goal, state.base_tensions, state.base_tensions, state);
    auto solver = kt_cosserat_sim::makeForwardSolver(model, kSolver);
    solver->setFrictionState(state);
    const kt_cosserat_sim::RodSolution rod = solver->solve(r.tensions);
    EXPECT_TRUE(rod.converged) << rod.message;
    EXPECT_NEAR((rod.tipPosition() - goal).norm(), r.distance, 1e-8);
    EXPECT_EQ(r.friction_state.base_tensions, solver->frictionState().base_tensions);
    EXPECT_TRUE(r.friction_state.sliding == solver->frictionState().sliding);
    EXPECT_EQ(r.friction_state.profile.size(), solver->frictionState().profile.size());
    return r;
  };
  const Vector4d released(4, 0.5, 0, 0);
  const Vector3d goal = tipFrom(model, A, released);
  const RefineResult from_A = check(A, goal), from_B = check(B, goal);
  for (const RefineResult* r : {&from_A, &from_B}) {
    EXPECT_EQ(r->status, RefineStatus::kReached) << r->message;
    EXPECT_LE(r->distance, o.tip_tolerance);
  }
  EXPECT_LE((from_A.tensions - released).lpNorm<Eigen::Infinity>(), 1e-3) << from_A.tensions.transpose();
  EXPECT_GT((from_A.tensions - from_B.tensions).lpNorm<Eigen::Infinity>(), 0.5) << from_B.tensions.transpose();

  const Vector4d after_B(5, 0.5, 0, 0);
  const Vector3d goal_B = tipFrom(model, B, after_B);
  const RefineResult own = check(B, goal_B), other = check(A, goal_B);
  EXPECT_EQ(own.status, RefineStatus::kReached) << own.message;
  EXPECT_LE((own.tensions - after_B).lpNorm<Eigen::Infinity>(), 1e-3) << own.tensions.transpose();
  EXPECT_EQ(other.status, RefineStatus::kNearest) << other.message;
  EXPECT_GT(other.distance, 5e-3);
}

// A walk of goals under mu = 0.2, each the tip of a small tension step without co-contraction applied from the state
// the walk's own commands left (so that it is reachable): the refiner, fed the state its previous answers left,
// reaches every goal within tip_tolerance on the friction model, from that state (checked independently), whatever
// direction each tendon moves in; a goal asked twice (a dwell) keeps its tensions to the refiner's tension_tolerance.
TEST(TipRefinerFriction, AWalkOfGoalsIsReachedFromTheCarriedState) {
  const kt_cosserat_sim::LimbModel model = withFriction(0.2);
  TipRefiner refiner(model, kSolver, RefinerOptions{});
  std::mt19937 random(5);
  std::uniform_real_distribution<double> step(-0.4, 0.4);
  Vector2d d(2.0, -1.0);
  kt_cosserat_sim::FrictionState state;  // the refiner's answers applied in order
  Vector4d previous = Vector4d::Zero();
  int reversals = 0;
  for (int k = 0; k < 25; ++k) {
    const Vector2d d_next = (d + Vector2d(step(random), step(random))).cwiseMax(-6.0).cwiseMin(6.0);
    reversals += (d_next - d).dot(d) < 0.0;
    d = d_next;
    const Vector4d T(std::max(d(0), 0.0), std::max(d(1), 0.0), std::max(-d(0), 0.0), std::max(-d(1), 0.0));
    const Vector3d goal = tipFrom(model, state, T);
    for (int repeat = 0; repeat < (k % 10 == 9 ? 2 : 1); ++repeat) {
      const RefineResult r = refiner.refine(goal, previous, previous, state);
      ASSERT_EQ(r.status, RefineStatus::kReached) << "step " << k << ": " << r.message;
      EXPECT_LE((tipFrom(model, state, r.tensions) - goal).norm(), RefinerOptions{}.tip_tolerance + 1e-8) << k;
      if (repeat == 1) {
        EXPECT_LE((r.tensions - previous).lpNorm<Eigen::Infinity>(), RefinerOptions{}.tension_tolerance) << k;
      }
      state = r.friction_state;
      previous = r.tensions;
    }
  }
  EXPECT_GT(reversals, 3);  // tendons changed direction along the walk
}

TEST(TipRefinerFriction, AFrictionStateOutsideTheBoxIsRefused) {
  TipRefiner refiner(withFriction(0.2), kSolver, RefinerOptions{});
  kt_cosserat_sim::FrictionState state;
  state.base_tensions(2) = std::numeric_limits<double>::quiet_NaN();
  try {
    refiner.refine(Vector3d(0.5, 0, 0), Vector4d::Zero(), Vector4d::Zero(), state);
    ADD_FAILURE() << "a non-finite friction state was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("friction state"), std::string::npos) << e.what();
  }
  state.base_tensions = Vector4d(0, 0, 11, 0);
  EXPECT_THROW(refiner.tip(Vector4d::Zero(), state), std::invalid_argument);
  state.base_tensions = Vector4d(1, 0, 0, 0);
  state.profile = {kt_cosserat_sim::Tensions::Constant(1.0)};  // not the solver's grid
  try {
    refiner.refine(Vector3d(0.5, 0, 0), Vector4d::Zero(), Vector4d::Zero(), state);
    ADD_FAILURE() << "a friction profile of the wrong size was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("friction state"), std::string::npos) << e.what();
  }
}
