// ManeuverPlanner (maneuver_planner.hpp): the law it relies on (the zero command puts the limb at rest whatever its
// history), goals made by other histories reached by approach maneuvers, every answer replayed command by command on an
// independent solver carrying the friction state, goals of a pull from rest answered by two commands, maneuvers off and
// mu = 0 giving TipRefiner's answers, the nearest tip of an unreachable goal, a loose search whose answers are still
// the limb's, bad options. The default limb in water, tendon friction 0.2.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "friction_limb.hpp"
#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_inverse/maneuver_planner.hpp"
#include "kt_inverse/tip_refiner.hpp"

using namespace kt_inverse;
using Eigen::Vector3d;
using Eigen::Vector4d;
using kt_cosserat_sim::FrictionState;

namespace {

using test::kSolver;
using test::withFriction;

// The limb: a solver of its own that applies commands in order, carrying its friction state.
class Limb {
 public:
  explicit Limb(const kt_cosserat_sim::LimbModel& model)
      : solver_(kt_cosserat_sim::makeForwardSolver(model, kSolver)) {}
  Vector3d apply(const Vector4d& T) {
    const kt_cosserat_sim::RodSolution rod = solver_->solve(T);
    EXPECT_TRUE(rod.converged) << rod.message;
    return rod.tipPosition();
  }
  // Every command of an answer in order; the tip after the last.
  Vector3d apply(const RefineResult& r) {
    for (const Vector4d& T : r.approach) apply(T);
    return apply(r.tensions);
  }
  const FrictionState& state() const { return solver_->frictionState(); }
  void setState(const FrictionState& s) { solver_->setFrictionState(s); }

 private:
  std::unique_ptr<kt_cosserat_sim::ForwardSolver> solver_;
};

// A maneuver's shape: [0 unless from rest, P], then F <= P (or P itself when nothing is released), at most 3 commands.
void expectManeuverShape(const RefineResult& r, bool from_rest) {
  ASSERT_LE(r.commands(), 3);
  std::size_t k = 0;
  if (!from_rest && r.maneuver()) {
    EXPECT_TRUE(r.approach[0].isZero(0.0)) << r.approach[0].transpose();
    ++k;
  }
  if (k < r.approach.size()) {
    const Vector4d& P = r.approach[k];
    EXPECT_TRUE((r.tensions.array() <= P.array()).all()) << "F " << r.tensions.transpose() << " P " << P.transpose();
  }
}

}  // namespace

// The law: after any history the zero command leaves every profile at zero and the tip at the rest tip, and a pull
// from there gives the tip of the same pull from FrictionState{} (the rest state).
TEST(ManeuverPlanner, TheZeroCommandPutsTheLimbAtRestWhateverItsHistory) {
  const kt_cosserat_sim::LimbModel model = withFriction(0.2);
  Limb fresh(model);
  const Vector3d rest = fresh.apply(Vector4d::Zero());
  const Vector4d P(6, 1, 0, 2.5);
  Limb from_rest(model);
  const Vector3d pulled = from_rest.apply(P);
  Limb limb(model);
  for (const Vector4d& T : {Vector4d(9, 0, 3, 1), Vector4d(5, 7, 2, 0), Vector4d(3, 2, 8, 4)}) limb.apply(T);
  ASSERT_FALSE(limb.state().profile.empty());
  EXPECT_LE((limb.apply(Vector4d::Zero()) - rest).norm(), 1e-9);
  for (const auto& point : limb.state().profile) EXPECT_TRUE(point.isZero(0.0)) << point.transpose();
  EXPECT_LE((limb.apply(P) - pulled).norm(), 1e-8);
}

// Goals made by another history (a walk of all four tensions and jumps, the tips by a solver carrying that history's
// friction state), from rest: the planner reaches more of them within tip_tolerance than the single command from its
// own state does (TipRefiner, every piece), all but at most two (measured: 15 of 16 in either order of the single
// command, against 10 and 9; 10 of 16 before the overshoot's saturation bound was dropped), and every answer, maneuver
// or not, replays command by command on an independent limb to the tip and the friction state it reports.
TEST(ManeuverPlanner, GoalsOfAnotherHistoryAreReachedByManeuvers) {
  const kt_cosserat_sim::LimbModel model = withFriction(0.2);
  std::mt19937 random(3);
  std::normal_distribution<double> step(0.0, 0.4);
  std::uniform_real_distribution<double> uniform(0.0, 10.0);
  Limb history(model);
  std::vector<Vector3d> goals;
  Vector4d T = Vector4d::Zero();
  for (int k = 0; k < 16; ++k) {
    for (int i = 0; i < 4; ++i) T(i) = k < 12 ? std::clamp(T(i) + step(random), 0.0, 10.0) : uniform(random);
    goals.push_back(history.apply(T));
  }
  const RefinerOptions o;
  RefinerOptions every_piece = o;  // every piece, no restarts (they only look for the nearest tip of a miss)
  every_piece.restarts = 0;
  TipRefiner single(model, kSolver, every_piece);
  for (const bool single_first : {true, false}) {
    SCOPED_TRACE(single_first ? "single command first" : "single command after the solved maneuvers");
    ManeuverOptions order;
    order.single_first = single_first;
    ManeuverPlanner planner(model, kSolver, o, order);
    Limb limb(model);
    Vector4d previous = Vector4d::Zero();
    int maneuvers = 0, reached = 0, single_reached = 0;
    for (std::size_t k = 0; k < goals.size(); ++k) {
      const FrictionState state = limb.state();
      single_reached += single.refine(goals[k], previous, previous, state).distance <= o.reach_tolerance;
      const RefineResult r = planner.plan(goals[k], previous, previous, state);
      ASSERT_NE(r.status, RefineStatus::kSolverFailed) << "goal " << k << ": " << r.message;
      expectManeuverShape(r, k == 0);
      maneuvers += r.maneuver();
      const Vector3d tip = limb.apply(r);
      EXPECT_LE((tip - r.tip).norm(), 1e-8) << "goal " << k;
      EXPECT_NEAR((tip - goals[k]).norm(), r.distance, 1e-8) << "goal " << k;
      EXPECT_EQ(r.reachable, r.distance <= o.reach_tolerance) << "goal " << k;
      reached += r.reachable;
      EXPECT_EQ(r.friction_state.base_tensions, limb.state().base_tensions);
      EXPECT_TRUE(r.friction_state.sliding == limb.state().sliding);
      previous = r.tensions;
    }
    EXPECT_GT(reached, single_reached);
    EXPECT_GE(reached, static_cast<int>(goals.size()) - 2) << single_reached;
    EXPECT_GT(maneuvers, 0);
  }
}

// A goal exactly on a maneuver (the tip of [0, P, F] after another history) from a state whose single commands
// cannot reach it: reached, with at most three commands.
TEST(ManeuverPlanner, TheTipOfAManeuverIsReachedFromAnotherState) {
  const kt_cosserat_sim::LimbModel model = withFriction(0.2);
  Limb other(model);
  other.apply(Vector4d(6, 0, 0, 1));
  other.apply(Vector4d::Zero());
  other.apply(Vector4d(5, 2, 0, 0));
  const Vector3d goal = other.apply(Vector4d(2.5, 1.5, 0, 0));
  Limb limb(model);
  limb.apply(Vector4d(0, 0, 4, 3));
  const FrictionState state = limb.state();
  const RefinerOptions o;
  ManeuverPlanner planner(model, kSolver, o, ManeuverOptions{});
  const RefineResult r = planner.plan(goal, Vector4d(2.5, 1.5, 0, 0), state.base_tensions, state);
  EXPECT_EQ(r.status, RefineStatus::kReached) << r.message;
  EXPECT_LE(r.distance, o.reach_tolerance);
  expectManeuverShape(r, false);
  EXPECT_LE((limb.apply(r) - goal).norm(), o.reach_tolerance + 1e-8);
}

// Goals that a pull from rest reaches (each tendon pulled from 0 N: the plain capstan law, nothing released), from a
// state whose stuck profiles keep every single command 3.5-43 mm off them, with no memory of solved maneuvers: each
// is reached by the release to rest and one pull, two commands.
TEST(ManeuverPlanner, AGoalOfAPullFromRestIsReachedByTheReleaseAndOnePull) {
  const kt_cosserat_sim::LimbModel model = withFriction(0.2);
  const RefinerOptions o;
  RefinerOptions every_piece = o;
  every_piece.restarts = 0;
  TipRefiner single(model, kSolver, every_piece);
  // The pull from rest, and the history of the limb that is to reach its tip.
  const std::vector<std::pair<Vector4d, std::vector<Vector4d>>> cases{
      {Vector4d(0.5, 7, 2, 0), {Vector4d(0, 6, 9, 1), Vector4d(4, 0.5, 1, 0)}},
      {Vector4d(3, 3, 6, 6), {Vector4d(9, 9, 9, 9), Vector4d(2, 2, 2, 2)}},
      {Vector4d(8, 2, 0, 0), {Vector4d(0, 6, 9, 1), Vector4d(4, 0.5, 1, 0)}}};
  for (const auto& [P, history] : cases) {
    Limb other(model);
    const Vector3d goal = other.apply(P);
    Limb limb(model);
    for (const Vector4d& T : history) limb.apply(T);
    const FrictionState state = limb.state();
    EXPECT_GT(single.refine(goal, state.base_tensions, state.base_tensions, state).distance, 1e-3) << P.transpose();
    ManeuverPlanner planner(model, kSolver, o, ManeuverOptions{});
    const RefineResult r = planner.plan(goal, state.base_tensions, state.base_tensions, state);
    EXPECT_EQ(r.status, RefineStatus::kReached) << P.transpose() << ": " << r.distance;
    ASSERT_EQ(r.commands(), 2) << P.transpose();
    EXPECT_TRUE(r.approach[0].isZero(0.0)) << r.approach[0].transpose();
    EXPECT_LE((limb.apply(r) - goal).norm(), o.tip_tolerance + 1e-8);
  }
}

// Goals of co-contracted jumps, [0, max(A, B), B] in effect, whose overshoot exceeds the one at which a tendon's own
// release slides it fully (tendon 2 pulled to 4.3 N and released to 0.1 N, tendon 4 from 9.6 N to 0.6 N): the pull
// still moves the tip through the other tendons' stuck profiles, so such a goal is reached, from rest and from another
// state, with no memory of solved maneuvers.
TEST(ManeuverPlanner, GoalsPastTheOvershootThatSlidesATendonFullyAreReached) {
  const kt_cosserat_sim::LimbModel model = withFriction(0.2);
  const RefinerOptions o;
  const std::vector<std::pair<Vector4d, Vector4d>> jumps{
      {Vector4d(0.760, 4.326, 2.445, 9.084), Vector4d(2.040, 0.115, 4.269, 5.691)},
      {Vector4d(1.614, 8.673, 4.702, 9.597), Vector4d(4.997, 7.530, 5.551, 0.614)}};
  for (const auto& [A, B] : jumps) {
    Limb other(model);
    other.apply(A);
    const Vector3d goal = other.apply(B);
    for (const bool from_rest : {true, false}) {
      Limb limb(model);
      if (!from_rest) limb.apply(Vector4d(0, 3, 6, 1));
      const FrictionState state = limb.state();
      ManeuverPlanner planner(model, kSolver, o, ManeuverOptions{});
      const RefineResult r = planner.plan(goal, B, state.base_tensions, state);
      EXPECT_EQ(r.status, RefineStatus::kReached) << A.transpose() << " then " << B.transpose() << ": " << r.distance;
      expectManeuverShape(r, from_rest);
      EXPECT_LE((limb.apply(r) - goal).norm(), o.reach_tolerance + 1e-8);
    }
  }
}

// Maneuvers off, and any limb without friction: TipRefiner's answer, bit for bit, one command.
TEST(ManeuverPlanner, WithoutManeuversOrFrictionTheAnswerIsTheRefiners) {
  const Vector3d goal(0.42, 0.08, -0.05);
  const Vector4d guess(2, 1, 0, 0);
  for (const double mu : {0.0, 0.2}) {
    ManeuverOptions off;
    off.enabled = mu == 0.0;  // mu = 0 with maneuvers on
    ManeuverPlanner planner(withFriction(mu), kSolver, RefinerOptions{}, off);
    TipRefiner refiner(withFriction(mu), kSolver, RefinerOptions{});
    const RefineResult a = planner.plan(goal, guess, guess), b = refiner.refine(goal, guess, guess);
    EXPECT_EQ(a.tensions, b.tensions) << mu;
    EXPECT_EQ(a.tip, b.tip) << mu;
    EXPECT_EQ(a.solves, b.solves) << mu;
    EXPECT_EQ(a.commands(), 1) << mu;
  }
}

// A search far looser than the limb (tips about 1e-5 m off, ten times tip_tolerance): every answer is still the limb's
// at its own tolerance, its replayed tip the one reported and within tip_tolerance of the goal, since an answer the
// search put onto the goal is searched on at the limb's tolerance.
TEST(ManeuverPlanner, ALooseSearchStillGivesAnswersWithinTipToleranceAtTheLimbsTolerance) {
  const kt_cosserat_sim::LimbModel model = withFriction(0.2);
  Limb history(model);
  std::vector<Vector3d> goals;
  for (const Vector4d& T :
       {Vector4d(4, 1, 0, 2), Vector4d(4.5, 1, 0.5, 2), Vector4d(1, 6, 2, 0), Vector4d(1, 5, 2, 0.5)})
    goals.push_back(history.apply(T));
  const RefinerOptions o;
  ManeuverOptions loose;
  loose.search_tolerance = 1e-5;
  ManeuverPlanner planner(model, kSolver, o, loose);
  Limb limb(model);
  Vector4d previous = Vector4d::Zero();
  for (std::size_t k = 0; k < goals.size(); ++k) {
    const RefineResult r = planner.plan(goals[k], previous, previous, limb.state());
    EXPECT_EQ(r.status, RefineStatus::kReached) << "goal " << k << ": " << r.message;
    EXPECT_LE(r.distance, o.tip_tolerance) << "goal " << k;
    const Vector3d tip = limb.apply(r);
    EXPECT_LE((tip - r.tip).norm(), 1e-8) << "goal " << k;
    EXPECT_LE((tip - goals[k]).norm(), o.tip_tolerance + 1e-8) << "goal " << k;
    previous = r.tensions;
  }
}

// A goal no maneuver reaches (far outside the workspace): the nearest tip, its commands replaying to it.
TEST(ManeuverPlanner, AnUnreachableGoalGetsItsNearestTip) {
  const kt_cosserat_sim::LimbModel model = withFriction(0.2);
  ManeuverPlanner planner(model, kSolver, RefinerOptions{}, ManeuverOptions{});
  Limb limb(model);
  limb.apply(Vector4d(3, 0, 1, 2));
  const FrictionState state = limb.state();
  const Vector3d goal(0.3, 0.0, 0.0);
  const RefineResult r = planner.plan(goal, Vector4d(3, 0, 1, 2), Vector4d(3, 0, 1, 2), state);
  EXPECT_EQ(r.status, RefineStatus::kNearest) << r.message;
  EXPECT_FALSE(r.reachable);
  EXPECT_GT(r.distance, 0.1);
  EXPECT_NEAR((limb.apply(r) - goal).norm(), r.distance, 1e-8);
  // The search is bounded: max_solves, the start under way and the bounded search for the nearest single command
  // (measured: 2783 solves).
  EXPECT_LE(r.solves, 3 * ManeuverOptions{}.max_solves) << r.solves;
}

TEST(ManeuverPlanner, RejectsBadOptionsAndInput) {
  const kt_cosserat_sim::LimbModel model = withFriction(0.2);
  const auto with = [](auto set) {
    ManeuverOptions o;
    set(o);
    return o;
  };
  for (const auto& [field, bad] : std::vector<std::pair<std::string, ManeuverOptions>>{
           {"single_pieces", with([](ManeuverOptions& o) { o.single_pieces = 0; })},
           {"max_iterations", with([](ManeuverOptions& o) { o.max_iterations = 0; })},
           {"starts", with([](ManeuverOptions& o) { o.starts = 0; })},
           {"memory_starts", with([](ManeuverOptions& o) { o.memory_starts = o.starts + 1; })},
           {"memory_starts", with([](ManeuverOptions& o) { o.memory_starts = -1; })},
           {"max_solves", with([](ManeuverOptions& o) { o.max_solves = 0; })},
           {"memory", with([](ManeuverOptions& o) { o.memory = -1; })},
           {"search_tolerance", with([](ManeuverOptions& o) { o.search_tolerance = -1e-7; })},
           {"search_tolerance", with([](ManeuverOptions& o) { o.search_tolerance = std::nan(""); })},
           {"search_tolerance", with([](ManeuverOptions& o) { o.search_tolerance = 1.0; })}}) {
    try {
      ManeuverPlanner planner(model, kSolver, RefinerOptions{}, bad);
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
  ManeuverPlanner planner(model, kSolver, RefinerOptions{}, ManeuverOptions{});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(planner.plan(Vector3d(nan, 0, 0), Vector4d::Zero(), Vector4d::Zero()), std::invalid_argument);
  // After a rejected input a good one gets its answer.
  Limb limb(model);
  const Vector3d goal = limb.apply(Vector4d(2, 1, 0, 0));
  EXPECT_EQ(planner.plan(goal, Vector4d::Zero(), Vector4d::Zero()).status, RefineStatus::kReached);
}
