// ClosedLoopIk against a simulated limb (the Cosserat model, in water), driven as the executor drives it: one call
// per command, the state after the command fed back. On a limb equal to the IK model the first command reaches the
// goal; on limbs with Young's modulus x1.2 and x0.8 five corrections reach it within 0.5 mm (the goals are the limb's
// tips), a strongly bent goal near the stiffer limb's fold included; an unreachable goal is reported with its nearest
// distance; bad input changes nothing. The errors per step are written to the test log (the mismatch figures of
// inverse_node.md).
#include "closed_loop_ik.hpp"
#include "friction_goals.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

namespace kt_inverse {
namespace inverse_node {
namespace {

using kt_cosserat_sim::LimbModel;
using kt_cosserat_sim::SolverOptions;

// Tensions whose tips are the goals: those of the node's rostests, "3 9 1 4", "6 2 5 1", "1 1 8 3", N.
const Eigen::Vector4d kGoalTensions[] = {{3, 9, 1, 4}, {6, 2, 5, 1}, {1, 1, 8, 3}};

class SimulatedLimb {
 public:
  explicit SimulatedLimb(double modulus_scale, double tendon_friction = 0.0) {
    LimbModel model;
    model.material.youngs_modulus *= modulus_scale;
    model.tendon_friction = tendon_friction;
    solver_ = kt_cosserat_sim::makeForwardSolver(model, SolverOptions{});
  }
  Eigen::Vector3d tip(const Eigen::Vector4d& T) {
    const kt_cosserat_sim::RodSolution s = solver_->solve(T);
    EXPECT_TRUE(s.converged) << s.message;
    return s.tipPosition();
  }
  const kt_cosserat_sim::FrictionState& frictionState() const { return solver_->frictionState(); }

 private:
  std::unique_ptr<kt_cosserat_sim::ForwardSolver> solver_;
};

std::unique_ptr<ClosedLoopIk> makeIk(const FeedbackOptions& feedback = FeedbackOptions{}) {
  return std::make_unique<ClosedLoopIk>(loadPredictor(shippedModelPath(ModelKind::kFfnn)), LimbModel{}, SolverOptions{},
                                        RefinerOptions{}, feedback);
}

// |measured - goal| after each of `commands` commands for `goal`, the limb starting at rest (or where it is).
std::vector<double> drive(ClosedLoopIk& ik, SimulatedLimb& limb, const Eigen::Vector3d& goal, int commands,
                          Eigen::Vector4d& T) {
  std::vector<double> errors;
  Eigen::Vector3d tip = limb.tip(T);
  for (int k = 0; k < commands; ++k) {
    T = ik.predict(tip, T, goal);
    EXPECT_TRUE((T.array() >= 0.0).all() && (T.array() <= 10.0).all());
    tip = limb.tip(T);
    errors.push_back((tip - goal).norm());
  }
  return errors;
}

TEST(ClosedLoopIk, MatchedLimbIsReachedByTheFirstCommand) {
  auto ik = makeIk();
  SimulatedLimb limb(1.0);
  Eigen::Vector4d T = Eigen::Vector4d::Zero();
  for (const Eigen::Vector4d& tensions : kGoalTensions) {
    const Eigen::Vector3d goal = limb.tip(tensions);
    const std::vector<double> errors = drive(*ik, limb, goal, 1, T);
    EXPECT_LT(errors[0], 1e-5);
    ASSERT_TRUE(ik->last().has_value());
    EXPECT_TRUE(ik->last()->reachable);
    EXPECT_EQ(ik->last()->corrections, 0);
    EXPECT_LT((ik->last()->model_tip - goal).norm(), 1e-5);
  }
}

// The limb's tip surface differs from the model's (the tip moves on a surface: only T1 - T3 and T2 - T4 bend the
// rod), so the goals are tips of the simulated limb: reachable by it, a few millimetres off the model's surface.
TEST(ClosedLoopIk, MismatchedLimbsAreReachedWithinHalfAMillimetreInFiveCorrections) {
  for (const double scale : {1.2, 0.8}) {
    auto ik = makeIk();
    SimulatedLimb limb(scale);
    Eigen::Vector4d T = Eigen::Vector4d::Zero();
    for (const Eigen::Vector4d& tensions : kGoalTensions) {
      const Eigen::Vector3d goal = limb.tip(tensions);
      const std::vector<double> errors = drive(*ik, limb, goal, 6, T);
      std::printf("Young's modulus x%.1f, goal (%.4f %.4f %.4f): error after each command, mm:", scale, goal.x(),
                  goal.y(), goal.z());
      for (const double e : errors) std::printf(" %.4f", 1e3 * e);
      std::printf("\n");
      EXPECT_GT(errors.front(), 2e-3) << "the mismatch must matter for this test to mean anything";
      EXPECT_LT(errors.back(), 5e-4) << "scale " << scale;
      EXPECT_EQ(ik->last()->corrections, 5);
    }
  }
}

// A strongly bent goal: the stiffer limb's tip for (0, 2, 4, 7) N, off the model's surface. The model's nearest
// tensions lie near the limb's fold (its tip barely moves there, and the wrong way); the corrector must learn that
// weak response instead of refusing it, and then walks back along the limb's surface onto the goal.
TEST(ClosedLoopIk, StronglyBentGoalNearTheLimbsFoldIsReachedWithinHalfAMillimetreInFiveCorrections) {
  auto ik = makeIk();
  SimulatedLimb limb(1.2);
  Eigen::Vector4d T = Eigen::Vector4d::Zero();
  const Eigen::Vector3d goal = limb.tip(Eigen::Vector4d(0, 2, 4, 7));
  const std::vector<double> errors = drive(*ik, limb, goal, 6, T);
  std::printf("Young's modulus x1.2, goal of (0, 2, 4, 7) N: error after each command, mm:");
  for (const double e : errors) std::printf(" %.4f", 1e3 * e);
  std::printf("\n");
  EXPECT_GT(errors.front(), 1e-2) << "the goal must start far off for this test to mean anything";
  EXPECT_LT(errors.back(), 5e-4);
  EXPECT_EQ(ik->last()->corrections, 5);
}

TEST(ClosedLoopIk, UnreachableGoalReportsTheNearestDistance) {
  auto ik = makeIk();
  SimulatedLimb limb(1.0);
  Eigen::Vector4d T = Eigen::Vector4d::Zero();
  const Eigen::Vector3d goal(0.3, 0.0, 0.0);  // on the axis, half-way: no bend of the limb puts its tip there
  drive(*ik, limb, goal, 3, T);
  ASSERT_TRUE(ik->last().has_value());
  EXPECT_FALSE(ik->last()->reachable);
  EXPECT_GT(ik->last()->nearest_distance, 0.1);
  // At most the distance of the last model tip (every model tip is reachable); the true distance is 197.8 mm.
  EXPECT_LE(ik->last()->nearest_distance, (ik->last()->model_tip - goal).norm());
  std::printf("(0.3, 0, 0): nearest reachable distance %.4f mm\n", 1e3 * ik->last()->nearest_distance);
}

TEST(ClosedLoopIk, BadInputIsRefusedAndChangesNothing) {
  auto ik = makeIk();
  SimulatedLimb limb(1.0);
  Eigen::Vector4d T = Eigen::Vector4d::Zero();
  const Eigen::Vector3d goal = limb.tip(kGoalTensions[0]);
  drive(*ik, limb, goal, 1, T);
  const IkStep before = *ik->last();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ik->predict(limb.tip(T), T, Eigen::Vector3d(nan, 0, 0)), std::invalid_argument);
  EXPECT_THROW(ik->predict(Eigen::Vector3d(0, nan, 0), T, goal), std::invalid_argument);
  EXPECT_THROW(ik->predict(limb.tip(T), Eigen::Vector4d::Constant(nan), goal), std::invalid_argument);
  ASSERT_TRUE(ik->last().has_value());
  EXPECT_EQ(ik->last()->tensions, before.tensions);
  EXPECT_EQ(ik->last()->corrections, before.corrections);
  EXPECT_THROW(ClosedLoopIk(nullptr, LimbModel{}, SolverOptions{}, RefinerOptions{}, FeedbackOptions{}),
               std::invalid_argument);
}

// With tendon friction (mu = 0.2, on the IK model and on the limb) the IK model carries the friction state of the
// commands it returned: after every command, first or correction, it is the limb's (which applied the same commands);
// the model tip of each command is its tip from the state before it (an independent solver); on the matched limb the
// first command reaches each goal of a walk (tips of small steps applied from the limb's state, tendons moving both
// ways); on a stiffer limb the corrections run from the carried state; reset() puts it back at rest.
TEST(ClosedLoopIk, WithFrictionTheIkModelCarriesTheStateOfItsCommands) {
  LimbModel model;
  model.tendon_friction = 0.2;
  ClosedLoopIk ik(loadPredictor(shippedModelPath(ModelKind::kFfnn)), model, SolverOptions{}, RefinerOptions{},
                  FeedbackOptions{});
  // The tip of T applied from `state` on the model with Young's modulus x scale, by a solver of its own.
  const auto tipFrom = [&](const kt_cosserat_sim::FrictionState& state, const Eigen::Vector4d& T, double scale = 1.0) {
    LimbModel scaled = model;
    scaled.material.youngs_modulus *= scale;
    auto solver = kt_cosserat_sim::makeForwardSolver(scaled, SolverOptions{});
    solver->setFrictionState(state);
    return solver->solve(T).tipPosition();
  };
  const auto sameState = [](const kt_cosserat_sim::FrictionState& a, const kt_cosserat_sim::FrictionState& b) {
    return a.base_tensions == b.base_tensions && a.sliding == b.sliding;
  };
  const Eigen::Vector4d walk[] = {{2, 0, 0, 1}, {2.4, 0.3, 0, 0}, {2.1, 0.6, 0, 0}, {1.8, 0.2, 0, 0}, {2.2, 0, 0, 0.3}};
  for (const double scale : {1.0, 1.2}) {
    SimulatedLimb limb(scale, 0.2);  // at rest, as the IK model after reset()
    ik.reset();
    Eigen::Vector4d T = Eigen::Vector4d::Zero();
    Eigen::Vector3d tip = limb.tip(T);
    for (const Eigen::Vector4d& tensions : walk) {
      const Eigen::Vector3d goal = tipFrom(limb.frictionState(), tensions, scale);
      for (int command = 0; command < (scale == 1.0 ? 1 : 3); ++command) {
        const kt_cosserat_sim::FrictionState before = ik.frictionState();
        T = ik.predict(tip, T, goal);
        tip = limb.tip(T);
        EXPECT_TRUE(sameState(ik.frictionState(), limb.frictionState())) << "scale " << scale << ", " << T.transpose();
        EXPECT_TRUE(sameState(ik.frictionState(), kt_cosserat_sim::nextFrictionState(before, T)));
        EXPECT_LT((ik.last()->model_tip - tipFrom(before, T)).norm(), 1e-7) << "command " << command;
        if (scale == 1.0) {
          EXPECT_LT((tip - goal).norm(), 1e-5) << tensions.transpose();
        } else {
          std::printf("%s%.4f", command == 0 ? "mu 0.2, Young's modulus x1.2: error after each command, mm: " : " ",
                      1e3 * (tip - goal).norm());
        }
      }
      if (scale != 1.0) std::printf("\n");
    }
  }
  EXPECT_FALSE(sameState(ik.frictionState(), kt_cosserat_sim::FrictionState{}));
  ik.reset();
  EXPECT_TRUE(sameState(ik.frictionState(), kt_cosserat_sim::FrictionState{}));
}

// Hysteretic limbs that differ from the IK model (mu 0.2 with Young's modulus x1.2; mu 0.3 with the nominal one; the
// IK model at mu 0.2 and nominal): goals that limb reaches after other histories (friction_goals.hpp: releases and
// pulls, jumps, walk steps) are reached within 0.5 mm in at most 10 commands, approach maneuvers included, driven as
// the executor drives the IK (a plan is sent whole, each command answered by the limb's tip). The IK model is refitted
// to the limb on the way (ModelAdaptation), so that from the second goal on a goal takes its one plan; without the
// refit (adaptation off) the goal-by-goal offset correction needs more commands or misses some of them. The full
// measurement is kt_inverse_closed_loop_bench (inverse_node.md).
// Four goals of `limb_model` after other histories (friction_goals.hpp, seed 1), each driven as the executor drives
// the IK until the tip is within 0.5 mm or the goal has used its 10 commands (a plan is sent whole); the errors after
// each command are printed under `label`. Returns the goals reached, the maneuvers planned and the commands sent.
struct Driven {
  int reached = 0, maneuvers = 0, commands = 0;
};
Driven driveFourGoals(ClosedLoopIk& ik, const LimbModel& limb_model, const char* label) {
  auto limb = kt_cosserat_sim::makeForwardSolver(limb_model, SolverOptions{});
  test::FrictionGoals goals(limb_model, 1);
  Eigen::Vector4d T = Eigen::Vector4d::Zero();
  Eigen::Vector3d tip = limb->solve(T).tipPosition();
  Driven driven;
  for (int g = 0; g < 4; ++g) {
    const Eigen::Vector3d goal = goals.next();
    int sent = 0;
    double error = 0.0;
    std::printf("%s, goal %d: error after each command, mm:", label, g);
    do {
      const bool mid_plan = ik.pending() > 0;
      T = ik.predict(tip, T, goal);
      if (mid_plan || ik.pending() > 0) {
        EXPECT_GT(ik.last()->maneuvers, 0) << "a plan of several commands";
      }
      tip = limb->solve(T).tipPosition();
      error = (tip - goal).norm();
      ++sent;
      std::printf(" %.3f", 1e3 * error);
    } while (error > 5e-4 && (sent < 10 || ik.pending() > 0));
    std::printf("\n");
    EXPECT_LE(sent, 10);
    EXPECT_EQ(ik.last()->corrections, sent - 1);
    driven.reached += error <= 5e-4 ? 1 : 0;
    driven.maneuvers += ik.last()->maneuvers;
    driven.commands += sent;
  }
  return driven;
}

TEST(ClosedLoopIk, HystereticLimbsReachTheirGoalsWithinHalfAMillimetreInTenCommands) {
  for (const bool stiff : {true, false}) {
    LimbModel model, limb_model;
    model.tendon_friction = 0.2;
    limb_model.tendon_friction = stiff ? 0.2 : 0.3;
    if (stiff) limb_model.material.youngs_modulus *= 1.2;
    ClosedLoopIk ik(loadPredictor(shippedModelPath(ModelKind::kFfnn)), model, SolverOptions{}, RefinerOptions{},
                    FeedbackOptions{}, ManeuverOptions{}, 10);
    const Driven driven = driveFourGoals(ik, limb_model, stiff ? "mu 0.2, E x1.2" : "mu 0.3");
    EXPECT_EQ(driven.reached, 4) << (stiff ? "E x1.2" : "mu 0.3");
    EXPECT_GT(driven.maneuvers, 0) << "these goals need approach maneuvers";
    // The refit moved the IK model towards the limb's parameters.
    if (stiff) {
      EXPECT_NEAR(ik.model().material.youngs_modulus / limb_model.material.youngs_modulus, 1.0, 0.02);
    } else {
      EXPECT_NEAR(ik.model().tendon_friction, 0.3, 0.03);
    }
    ik.reset();
    EXPECT_EQ(ik.model().material.youngs_modulus, model.material.youngs_modulus) << "reset: the configured model";
    EXPECT_EQ(ik.model().tendon_friction, model.tendon_friction);
  }
}

// Without the refit the same goals of the mu 0.3 limb are missed within ten commands or cost more commands than with
// it (about twice as many, measured): the refit is what reaches them quickly (a test that it matters, and that
// AdaptationOptions::enabled turns it off).
TEST(ClosedLoopIk, WithoutTheRefitAHystereticLimbNeedsMoreCommands) {
  LimbModel model, limb_model;
  model.tendon_friction = 0.2;
  limb_model.tendon_friction = 0.3;
  AdaptationOptions off;
  off.enabled = false;
  const auto makeIk = [&](const AdaptationOptions& adaptation) {
    return ClosedLoopIk(loadPredictor(shippedModelPath(ModelKind::kFfnn)), model, SolverOptions{}, RefinerOptions{},
                        FeedbackOptions{}, ManeuverOptions{}, 10, adaptation);
  };
  ClosedLoopIk refitting = makeIk(AdaptationOptions{}), fixed = makeIk(off);
  const Driven with_refit = driveFourGoals(refitting, limb_model, "mu 0.3, refit");
  const Driven without = driveFourGoals(fixed, limb_model, "mu 0.3, no refit");
  EXPECT_EQ(with_refit.reached, 4);
  EXPECT_TRUE(without.reached < 4 || without.commands > with_refit.commands + 4)
      << without.reached << " reached in " << without.commands << " commands, with the refit " << with_refit.commands;
  EXPECT_EQ(fixed.model().tendon_friction, 0.2) << "no refit";
}

}  // namespace
}  // namespace inverse_node
}  // namespace kt_inverse
