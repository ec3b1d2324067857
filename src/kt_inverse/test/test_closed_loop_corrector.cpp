// ClosedLoopCorrector on synthetic plants m = H(d) (the measured tip for the pair differences d): a matched linear
// plant is corrected in one step, mismatched linear and nonlinear ones converge in a few, the error normal to the
// limb's surface is ignored, the step and the box bound every command, the co-contraction is held, a plant that
// does not respond cannot make the estimate singular, and bad options / inputs are refused.
#include "closed_loop_corrector.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <vector>

namespace kt_inverse {
namespace inverse_node {
namespace {

using Plant = std::function<Eigen::Vector3d(const Eigen::Vector2d&)>;

constexpr double kMaxTension = 10.0;                      // N
const Eigen::Vector3d kStraight(0.6, 0.0, 0.0);           // m, the tip of the unbent limb
const Eigen::Vector4d kFirstCommand(3.0, 0.0, 0.0, 2.0);  // N, d = (3, -2)

// The model's Jacobian: a pair difference of 1 N moves the tip by about 0.1 m, sideways and towards the base.
TipJacobian modelJacobian() {
  TipJacobian J;
  J << -0.02, -0.015, 0.1, 0.0, 0.0, 0.08;
  return J;
}

Eigen::Vector2d difference(const Eigen::Vector4d& T) { return Eigen::Vector2d(T(0) - T(2), T(1) - T(3)); }

// A linear limb whose response is the model's scaled and turned: a Young's modulus 20 % off bends it by about
// 1/1.2 or 1/0.8 of the model's deflection.
Plant linearPlant(double scale, double angle = 0.05) {
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(angle, Eigen::Vector3d(0.3, 0.4, 0.5).normalized()).matrix();
  const TipJacobian J = scale * turn * modelJacobian();
  return [=](const Eigen::Vector2d& d) -> Eigen::Vector3d { return kStraight + J * d; };
}

struct Outcome {
  std::vector<double> errors;  // |g - m| after the first command and after each correction, m
  std::vector<Eigen::Vector4d> commands;
};

Outcome run(ClosedLoopCorrector& corrector, const Plant& plant, const Eigen::Vector3d& goal, int corrections,
            const Eigen::Vector2d& co_contraction = Eigen::Vector2d::Zero()) {
  Outcome r;
  corrector.start(goal, kFirstCommand, modelJacobian(), co_contraction);
  Eigen::Vector4d command = kFirstCommand;
  for (int k = 0; k <= corrections; ++k) {
    r.commands.push_back(command);
    const Eigen::Vector3d measured = plant(difference(command));
    r.errors.push_back((goal - measured).norm());
    if (k < corrections) command = corrector.correct(measured);
  }
  return r;
}

TEST(ClosedLoopCorrector, MatchedPlantIsCorrectedInOneStep) {
  const Plant plant = linearPlant(1.0, 0.0);
  const Eigen::Vector3d goal = plant(Eigen::Vector2d(1.0, 2.5));
  FeedbackOptions options;
  options.max_step = 10.0;  // no trust region
  ClosedLoopCorrector corrector(options, kMaxTension);
  const Outcome r = run(corrector, plant, goal, 1);
  EXPECT_GT(r.errors[0], 0.1);
  EXPECT_LT(r.errors[1], 1e-12);
  EXPECT_LT((difference(r.commands[1]) - Eigen::Vector2d(1.0, 2.5)).norm(), 1e-12);
}

TEST(ClosedLoopCorrector, MismatchedPlantsConvergeBelowHalfAMillimetreInThreeCorrections) {
  for (const double scale : {1.0 / 1.2, 1.0 / 0.8}) {
    const Plant plant = linearPlant(scale);
    const Eigen::Vector3d goal = plant(Eigen::Vector2d(2.0, -1.0));
    FeedbackOptions options;
    options.max_step = 10.0;  // no trust region: the secant's own convergence
    ClosedLoopCorrector corrector(options, kMaxTension);
    const Outcome r = run(corrector, plant, goal, 4);
    SCOPED_TRACE("scale " + std::to_string(scale));
    EXPECT_GT(r.errors[0], 0.02);  // the uncorrected error is tens of millimetres
    EXPECT_LT(r.errors[3], 5e-4);
    EXPECT_LT(r.errors[4], 1e-5);
    for (std::size_t k = 1; k < r.errors.size(); ++k) EXPECT_LT(r.errors[k], r.errors[k - 1]);
  }
}

TEST(ClosedLoopCorrector, SecantBeatsTheModelJacobianAlone) {
  // A limb that responds 1.25 times the model along the tip's path: with the model's Jacobian alone the error
  // would shrink by |1 - 1.25| = 0.25 per step; the first secant update learns the scale along the step.
  const TipJacobian J = 1.25 * modelJacobian();
  const Plant plant = [=](const Eigen::Vector2d& d) -> Eigen::Vector3d { return kStraight + J * d; };
  const Eigen::Vector3d goal = plant(difference(kFirstCommand) + Eigen::Vector2d(0.4, 0.4));
  ClosedLoopCorrector corrector(FeedbackOptions{}, kMaxTension);
  const Outcome r = run(corrector, plant, goal, 2);
  EXPECT_NEAR(r.errors[1], 0.25 * r.errors[0], 1e-12);
  EXPECT_LT(r.errors[2], 1e-12);
}

TEST(ClosedLoopCorrector, NonlinearPlantConverges) {
  // Stiffening with the bend (a nonlinear H) and an offset.
  const Plant plant = [](const Eigen::Vector2d& d) -> Eigen::Vector3d {
    const Eigen::Vector3d bend = modelJacobian() * d;
    return kStraight + (0.8 + 0.5 * bend.norm()) * bend + Eigen::Vector3d(0.002, -0.001, 0.0);
  };
  const Eigen::Vector3d goal = plant(Eigen::Vector2d(1.5, 3.0));
  ClosedLoopCorrector corrector(FeedbackOptions{}, kMaxTension);
  const Outcome r = run(corrector, plant, goal, 10);
  EXPECT_LT(r.errors.back(), 1e-6);
}

TEST(ClosedLoopCorrector, ErrorNormalToTheSurfaceIsIgnored) {
  const Plant plant = linearPlant(0.9);
  const Eigen::Vector2d target(1.0, 1.0);
  const TipJacobian J =
      0.9 * Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.3, 0.4, 0.5).normalized()).matrix() * modelJacobian();
  const Eigen::Vector3d normal = J.col(0).cross(J.col(1)).normalized();
  const Eigen::Vector3d goal = plant(target) + 0.003 * normal;  // 3 mm off the limb's surface
  ClosedLoopCorrector corrector(FeedbackOptions{}, kMaxTension);
  const Outcome r = run(corrector, plant, goal, 8);
  EXPECT_NEAR(r.errors.back(), 0.003, 1e-5);  // the nearest point of the surface
  EXPECT_LT((difference(r.commands.back()) - target).norm(), 2e-3);
}

TEST(ClosedLoopCorrector, StepAndBoxBoundEveryCommandAndTheCoContractionIsHeld) {
  FeedbackOptions options;
  options.max_step = 0.5;
  ClosedLoopCorrector corrector(options, kMaxTension);
  // A goal the limb cannot reach within the box: the corrections walk there 0.5 N at a time and stop at the bound.
  const Plant plant = linearPlant(0.5);
  const Eigen::Vector3d goal = plant(Eigen::Vector2d(30.0, 30.0));
  const Eigen::Vector2d c(1.0, 2.0);
  const Outcome r = run(corrector, plant, goal, 40, c);
  for (std::size_t k = 1; k < r.commands.size(); ++k) {
    const Eigen::Vector4d& T = r.commands[k];
    ASSERT_TRUE(T.allFinite());
    EXPECT_TRUE((T.array() >= 0.0).all() && (T.array() <= kMaxTension).all());
    EXPECT_DOUBLE_EQ(std::min(T(0), T(2)), c(0));
    EXPECT_DOUBLE_EQ(std::min(T(1), T(3)), c(1));
    if (k >= 2) {
      EXPECT_LE((difference(T) - difference(r.commands[k - 1])).norm(), 0.5 + 1e-9);
    }
  }
  EXPECT_DOUBLE_EQ(r.commands.back()(0), kMaxTension);
  EXPECT_DOUBLE_EQ(r.commands.back()(1), kMaxTension);
}

TEST(ClosedLoopCorrector, UnresponsivePlantCannotMakeTheEstimateSingular) {
  const Plant plant = [](const Eigen::Vector2d&) -> Eigen::Vector3d { return kStraight; };  // a jammed limb
  ClosedLoopCorrector corrector(FeedbackOptions{}, kMaxTension);
  const Outcome r = run(corrector, plant, linearPlant(1.0)(Eigen::Vector2d(1.0, 1.0)), 10);
  for (const Eigen::Vector4d& T : r.commands) ASSERT_TRUE(T.allFinite());
  const Eigen::Vector2d sigma = Eigen::JacobiSVD<TipJacobian>(corrector.jacobian()).singularValues();
  const Eigen::Vector2d model = Eigen::JacobiSVD<TipJacobian>(modelJacobian()).singularValues();
  EXPECT_GE(sigma(1), ClosedLoopCorrector::kMinGain * model(1));
  EXPECT_LE(sigma(0), ClosedLoopCorrector::kMaxGain * model(0));
}

TEST(ClosedLoopCorrector, RejectsBadOptionsAndInputs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double gain : {0.0, -0.5, 1.5, nan}) {
    FeedbackOptions o;
    o.gain = gain;
    EXPECT_THROW(ClosedLoopCorrector(o, kMaxTension), std::invalid_argument) << "gain " << gain;
  }
  for (const double max_step : {0.0, -0.01, nan, std::numeric_limits<double>::infinity()}) {
    FeedbackOptions o;
    o.max_step = max_step;
    EXPECT_THROW(ClosedLoopCorrector(o, kMaxTension), std::invalid_argument) << "max_step " << max_step;
  }
  FeedbackOptions o;
  o.min_secant_step = -1e-6;
  EXPECT_THROW(ClosedLoopCorrector(o, kMaxTension), std::invalid_argument);
  EXPECT_THROW(ClosedLoopCorrector(FeedbackOptions{}, 0.0), std::invalid_argument);

  ClosedLoopCorrector corrector(FeedbackOptions{}, kMaxTension);
  const Eigen::Vector3d goal(0.5, 0.1, 0.1);
  EXPECT_THROW(corrector.correct(goal), std::logic_error);
  const Eigen::Vector2d c = Eigen::Vector2d::Zero();
  EXPECT_THROW(corrector.start(Eigen::Vector3d(nan, 0, 0), kFirstCommand, modelJacobian(), c), std::invalid_argument);
  EXPECT_THROW(corrector.start(goal, Eigen::Vector4d(11, 0, 0, 0), modelJacobian(), c), std::invalid_argument);
  EXPECT_THROW(corrector.start(goal, kFirstCommand, modelJacobian(), Eigen::Vector2d(-1, 0)), std::invalid_argument);
  TipJacobian rank_one = modelJacobian();
  rank_one.col(1) = 2.0 * rank_one.col(0);
  EXPECT_THROW(corrector.start(goal, kFirstCommand, rank_one, c), std::invalid_argument);
  corrector.start(goal, kFirstCommand, modelJacobian(), c);
  EXPECT_THROW(corrector.correct(Eigen::Vector3d(0, nan, 0)), std::invalid_argument);
  EXPECT_TRUE(corrector.correct(goal).allFinite());  // a refused input changes nothing
}

}  // namespace
}  // namespace inverse_node
}  // namespace kt_inverse
