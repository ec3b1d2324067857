// ClosedLoopCorrector on synthetic plants m = h(p) (the measured tip when the model puts its tip at p): the first
// correction is the integral step, a matched plant is left alone, mismatched linear and nonlinear plants converge in
// a few steps, the aim stays within max_correction, a plant that does not respond cannot make the estimate singular,
// and bad options / inputs are refused.
#include "closed_loop_corrector.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <vector>

namespace kt_inverse {
namespace inverse_node {
namespace {

using Plant = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;

const Eigen::Vector3d kGoal(0.45, 0.12, -0.08);  // m

// The errors |g - m| after the first command and after each of `corrections` corrections, for a model that
// reaches every aim exactly (p_k = aim).
std::vector<double> run(ClosedLoopCorrector& corrector, const Plant& plant, const Eigen::Vector3d& goal,
                        int corrections) {
  std::vector<double> errors;
  Eigen::Vector3d aim = corrector.start(goal);
  for (int k = 0; k <= corrections; ++k) {
    const Eigen::Vector3d measured = plant(aim);
    errors.push_back((goal - measured).norm());
    if (k < corrections) aim = corrector.correct(aim, measured);
  }
  return errors;
}

// A limb 20 % stiffer or softer than the model bends by about 1/1.2 or 1/0.8 of the model's deflection from the
// straight pose (0.6, 0, 0), plus a small rotation: the shape of the mismatch the corrector is for.
Plant scaledDeflection(double scale) {
  const Eigen::Vector3d straight(0.6, 0.0, 0.0);
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.3, 0.4, 0.5).normalized()).matrix();
  return [=](const Eigen::Vector3d& p) -> Eigen::Vector3d { return straight + scale * rotation * (p - straight); };
}

TEST(ClosedLoopCorrector, FirstCommandAimsAtTheGoalAndFirstCorrectionIsTheIntegralStep) {
  FeedbackOptions options;
  options.gain = 0.5;
  ClosedLoopCorrector corrector(options);
  EXPECT_EQ(corrector.start(kGoal), kGoal);
  const Eigen::Vector3d measured = kGoal + Eigen::Vector3d(0.01, -0.004, 0.002);
  const Eigen::Vector3d aim = corrector.correct(kGoal, measured);
  EXPECT_LT((aim - (kGoal + 0.5 * (kGoal - measured))).norm(), 1e-15);
}

TEST(ClosedLoopCorrector, MatchedPlantIsLeftAlone) {
  ClosedLoopCorrector corrector(FeedbackOptions{});
  corrector.start(kGoal);
  EXPECT_LT((corrector.correct(kGoal, kGoal) - kGoal).norm(), 1e-15);
  EXPECT_LT((corrector.correct(kGoal, kGoal) - kGoal).norm(), 1e-15);
  EXPECT_TRUE(corrector.mismatch().isIdentity(1e-15));
}

TEST(ClosedLoopCorrector, ScaledDeflectionConvergesBelowHalfAMillimetreInThreeCorrections) {
  for (const double scale : {1.0 / 1.2, 1.0 / 0.8}) {
    ClosedLoopCorrector corrector(FeedbackOptions{});
    const std::vector<double> errors = run(corrector, scaledDeflection(scale), kGoal, 4);
    SCOPED_TRACE("scale " + std::to_string(scale));
    EXPECT_GT(errors.front(), 0.02);  // the uncorrected error is tens of millimetres
    EXPECT_LT(errors[3], 5e-4);       // within half a millimetre after three corrections (four commands)
    EXPECT_LT(errors.back(), 1e-5);
    for (std::size_t k = 1; k < errors.size(); ++k) EXPECT_LT(errors[k], errors[k - 1]);
  }
}

TEST(ClosedLoopCorrector, SecantBeatsTheIntegralStepOnTheSamePlant) {
  // Along one direction a linear plant is learnt exactly by the first secant update: the second correction lands.
  const Plant plant = [](const Eigen::Vector3d& p) -> Eigen::Vector3d { return 1.25 * p; };
  FeedbackOptions options;
  options.max_correction = 0.5;  // the first error is 0.12 m
  ClosedLoopCorrector corrector(options);
  const std::vector<double> errors = run(corrector, plant, kGoal, 2);
  // Integral step alone: the error shrinks by |1 - 1.25| = 0.25 per step.
  EXPECT_NEAR(errors[1], 0.25 * errors[0], 1e-12);
  EXPECT_LT(errors[2], 1e-12);
  EXPECT_NEAR(corrector.mismatch()(0, 0), 1.0 + 0.25 * kGoal.x() * kGoal.x() / kGoal.squaredNorm(), 1e-12);
}

TEST(ClosedLoopCorrector, NonlinearPlantConvergesAndTheEstimateCarriesToTheNextGoal) {
  // Stiffness mismatch that grows with the deflection (a nonlinear h), and an offset.
  const Plant plant = [](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    const Eigen::Vector3d d = p - Eigen::Vector3d(0.6, 0.0, 0.0);
    return Eigen::Vector3d(0.6, 0.0, 0.0) + (0.8 + 0.5 * d.norm()) * d + Eigen::Vector3d(0.002, -0.001, 0.0);
  };
  ClosedLoopCorrector corrector(FeedbackOptions{});
  const std::vector<double> first = run(corrector, plant, kGoal, 5);
  EXPECT_LT(first.back(), 1e-6);
  // A nearby goal: the learnt mismatch makes its first correction better than the integral step.
  const Eigen::Vector3d next_goal = kGoal + Eigen::Vector3d(-0.01, 0.02, 0.01);
  const std::vector<double> carried = run(corrector, plant, next_goal, 1);
  ClosedLoopCorrector fresh(FeedbackOptions{});
  const std::vector<double> integral = run(fresh, plant, next_goal, 1);
  EXPECT_LT(carried[1], integral[1]);
  corrector.reset();
  EXPECT_TRUE(corrector.mismatch().isIdentity(0.0));
}

TEST(ClosedLoopCorrector, AimStaysWithinMaxCorrection) {
  FeedbackOptions options;
  options.max_correction = 0.01;
  ClosedLoopCorrector corrector(options);
  // A limb far from its model (its tip 0.2 m off wherever the model puts it): the aim moves no more than 10 mm.
  const Plant plant = [](const Eigen::Vector3d& p) -> Eigen::Vector3d { return p + Eigen::Vector3d(0.2, 0, 0); };
  Eigen::Vector3d aim = corrector.start(kGoal);
  for (int k = 0; k < 20; ++k) {
    aim = corrector.correct(aim, plant(aim));
    ASSERT_TRUE(aim.allFinite());
    EXPECT_LE((aim - kGoal).norm(), 0.01 + 1e-15);
  }
  EXPECT_NEAR((aim - kGoal).norm(), 0.01, 1e-12);  // pinned at the bound, towards reducing the error
  EXPECT_LT(aim.x(), kGoal.x());
}

TEST(ClosedLoopCorrector, UnresponsivePlantCannotMakeTheEstimateSingular) {
  // The tip does not move whatever the command (a jammed limb): a secant update would zero B.
  const Plant plant = [](const Eigen::Vector3d&) -> Eigen::Vector3d { return Eigen::Vector3d(0.6, 0.0, 0.0); };
  ClosedLoopCorrector corrector(FeedbackOptions{});
  Eigen::Vector3d aim = corrector.start(kGoal);
  for (int k = 0; k < 10; ++k) {
    aim = corrector.correct(aim, plant(aim));
    ASSERT_TRUE(aim.allFinite());
    EXPECT_LE((aim - kGoal).norm(), FeedbackOptions{}.max_correction + 1e-15);
  }
  const Eigen::Vector3d sigma = Eigen::JacobiSVD<Eigen::Matrix3d>(corrector.mismatch()).singularValues();
  EXPECT_GE(sigma(2), ClosedLoopCorrector::kMinGain);
  EXPECT_LE(sigma(0), ClosedLoopCorrector::kMaxGain);
}

TEST(ClosedLoopCorrector, RejectsBadOptionsAndInputs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double gain : {0.0, -0.5, 1.5, nan}) {
    FeedbackOptions o;
    o.gain = gain;
    EXPECT_THROW(ClosedLoopCorrector{o}, std::invalid_argument) << "gain " << gain;
  }
  for (const double max_correction : {0.0, -0.01, nan, std::numeric_limits<double>::infinity()}) {
    FeedbackOptions o;
    o.max_correction = max_correction;
    EXPECT_THROW(ClosedLoopCorrector{o}, std::invalid_argument) << "max_correction " << max_correction;
  }
  FeedbackOptions o;
  o.min_secant_step = -1e-6;
  EXPECT_THROW(ClosedLoopCorrector{o}, std::invalid_argument);

  ClosedLoopCorrector corrector(FeedbackOptions{});
  EXPECT_THROW(corrector.correct(kGoal, kGoal), std::logic_error);
  EXPECT_THROW(corrector.start(Eigen::Vector3d(nan, 0, 0)), std::invalid_argument);
  corrector.start(kGoal);
  EXPECT_THROW(corrector.correct(kGoal, Eigen::Vector3d(0, nan, 0)), std::invalid_argument);
  EXPECT_THROW(corrector.correct(Eigen::Vector3d(0, 0, nan), kGoal), std::invalid_argument);
  // A refused input changes nothing: the next good measurement is corrected as usual.
  EXPECT_TRUE(corrector.correct(kGoal, kGoal).isApprox(kGoal));
}

}  // namespace
}  // namespace inverse_node
}  // namespace kt_inverse
