// Discretisation, symmetry, warm start, input validation and the agreement of the two solution paths.
#include "kt_cosserat_sim/forward_solver.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace kt_cosserat_sim;

namespace {

LimbModel modelWithGravity(bool gravity) {
  LimbModel model;
  if (!gravity) model.environment.gravity = 0.0;
  return model;
}

// Extreme single-tendon and co-contraction cases plus seeded uniform draws over [0, 10] N.
std::vector<Tensions> sampleTensions(int random_count) {
  std::vector<Tensions> samples = {Tensions(10, 0, 0, 0),  Tensions(0, 10, 0, 0),    Tensions(10, 10, 0, 0),
                                   Tensions(10, 0, 10, 0), Tensions(10, 10, 10, 10), Tensions(10, 5, 0, 0)};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(0.0, 10.0);
  for (int k = 0; k < random_count; ++k) samples.emplace_back(uniform(rng), uniform(rng), uniform(rng), uniform(rng));
  return samples;
}

Eigen::Vector3d solveTip(ForwardSolver& solver, const Tensions& T) {
  const RodSolution solution = solver.solve(T);
  EXPECT_TRUE(solution.converged) << solution.message << " for " << T.transpose();
  return solution.tipPosition();
}

}  // namespace

class BothGravities : public ::testing::TestWithParam<bool> {};

TEST_P(BothGravities, DefaultNodeCountIsWithinFiftyMicrometresOfFourTimesFiner) {
  const LimbModel model = modelWithGravity(GetParam());
  SolverOptions fine;
  fine.nodes = 4 * (SolverOptions{}.nodes - 1) + 1;
  auto coarse_solver = makeForwardSolver(model, SolverOptions{});
  auto fine_solver = makeForwardSolver(model, fine);
  double worst = 0.0;
  for (const Tensions& T : sampleTensions(40)) {
    worst = std::max(worst, (solveTip(*coarse_solver, T) - solveTip(*fine_solver, T)).norm());
  }
  EXPECT_LT(worst, 0.05e-3);
}

TEST_P(BothGravities, OppositeEqualTensionsKeepTheRodStraight) {
  auto solver = makeForwardSolver(modelWithGravity(GetParam()), SolverOptions{});
  for (const Tensions& T : {Tensions(5, 0, 5, 0), Tensions(0, 7, 0, 7), Tensions(3, 3, 3, 3)}) {
    const RodSolution solution = solver->solve(T);
    ASSERT_TRUE(solution.converged) << solution.message;
    for (const Eigen::Vector3d& p : solution.p) {
      EXPECT_NEAR(0.0, p.y(), 1e-12);
      EXPECT_NEAR(0.0, p.z(), 1e-12);
    }
    EXPECT_NEAR(0.6, solution.tipPosition().x(), 1e-12);
  }
}

TEST_P(BothGravities, ShiftingTensionsByOneTendonRotatesTheTipByNinetyDegreesAboutX) {
  auto solver = makeForwardSolver(modelWithGravity(GetParam()), SolverOptions{});
  const Eigen::Matrix3d quarter_turn = Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (const Tensions& T : sampleTensions(5)) {
    const Tensions shifted(T(3), T(0), T(1), T(2));  // tendon i's tension moves to tendon i + 1
    const Eigen::Vector3d tip = solveTip(*solver, T);
    const Eigen::Vector3d shifted_tip = solveTip(*solver, shifted);
    // Exact by symmetry; with gravity each solve stops within its tolerance (tip to about 5e-9 m).
    EXPECT_LT((shifted_tip - quarter_turn * tip).norm(), 5e-8) << T.transpose();
  }
}

TEST_P(BothGravities, TwoStageAndShootingAgree) {
  const LimbModel model = modelWithGravity(GetParam());
  SolverOptions fine_two_stage;
  fine_two_stage.nodes = 4 * (SolverOptions{}.nodes - 1) + 1;
  auto two_stage = makeForwardSolver(model, fine_two_stage, SolverKind::kTwoStage);
  auto shooting = makeForwardSolver(model, SolverOptions{}, SolverKind::kShooting);
  for (const Tensions& T : {Tensions(1, 0, 0, 0), Tensions(3, 9, 1, 4), Tensions(10, 0, 0, 0), Tensions(2, 8, 6, 0),
                            Tensions(10, 10, 0, 0)}) {
    const RodSolution a = two_stage->solve(T);
    const RodSolution b = shooting->solve(T);
    ASSERT_TRUE(a.converged && b.converged) << a.message << b.message;
    // Compare the whole backbone at the shooting solver's nodes (every fourth fine node). The bound is set by the
    // shooting solver's Runge-Kutta discretisation on the most curled shapes.
    for (std::size_t k = 0; k < b.nodeCount(); ++k) {
      EXPECT_LT((a.p[4 * k] - b.p[k]).norm(), 1e-6) << "node " << k << " for " << T.transpose();
      EXPECT_LT((a.R[4 * k] - b.R[k]).norm(), 1e-4) << "node " << k << " for " << T.transpose();
    }
  }
}

TEST_P(BothGravities, WarmStartGivesTheColdSolution) {
  const LimbModel model = modelWithGravity(GetParam());
  auto warm = makeForwardSolver(model, SolverOptions{});
  auto cold = makeForwardSolver(model, SolverOptions{});
  Tensions T = Tensions::Zero();
  for (int step = 0; step < 20; ++step) {
    T = (T + Tensions(0.4, 0.1, 0.0, 0.3)).cwiseMin(10.0);
    cold->resetWarmStart();
    EXPECT_LT((solveTip(*warm, T) - solveTip(*cold, T)).norm(), 1e-8);
  }
}

INSTANTIATE_TEST_SUITE_P(GravityOffAndOn, BothGravities, ::testing::Values(false, true));

TEST(Gravity, NeutralBuoyancyEqualsNoGravity) {
  LimbModel neutral;
  neutral.environment.fluid_density = neutral.material.density;
  auto a = makeForwardSolver(neutral, SolverOptions{});
  auto b = makeForwardSolver(modelWithGravity(false), SolverOptions{});
  const Tensions T(4, 1, 0, 2);
  EXPECT_LT((solveTip(*a, T) - solveTip(*b, T)).norm(), 1e-12);
}

TEST(Gravity, HangingWeightStraightensTheBentLimb) {
  auto with = makeForwardSolver(modelWithGravity(true), SolverOptions{});
  auto without = makeForwardSolver(modelWithGravity(false), SolverOptions{});
  const Tensions T(5, 0, 0, 0);
  // Gravity along +x pulls the tip back toward the hanging rest axis.
  EXPECT_GT(solveTip(*with, T).x(), solveTip(*without, T).x() + 0.01);
}

TEST(InputValidation, RejectsBadTensionsAndKeepsTheWarmStart) {
  auto solver = makeForwardSolver(modelWithGravity(true), SolverOptions{});
  const Tensions good(2, 0, 1, 0);
  const Eigen::Vector3d tip = solveTip(*solver, good);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const Tensions& bad :
       {Tensions(nan, 0, 0, 0), Tensions(0, -1, 0, 0), Tensions(0, 0, 10.5, 0), Tensions(0, 0, 0, inf)}) {
    const RodSolution rejected = solver->solve(bad);
    EXPECT_EQ(SolveStatus::kInvalidInput, rejected.status);
    EXPECT_FALSE(rejected.converged);
    EXPECT_NE(std::string::npos, rejected.message.find("tendon")) << rejected.message;
    EXPECT_TRUE(rejected.p.empty());
  }
  const RodSolution again = solver->solve(good);
  EXPECT_EQ(1, again.iterations) << "the warm start should already be in equilibrium";
  EXPECT_LT((again.tipPosition() - tip).norm(), 1e-9);
}

TEST(InputValidation, RejectsBadModelsAndOptions) {
  LimbModel model;
  model.geometry.length = -1.0;
  EXPECT_THROW(makeForwardSolver(model, SolverOptions{}), std::invalid_argument);
  model = LimbModel{};
  model.geometry.tendon_offset_tip = 0.02;  // outside the 10 mm tip radius
  EXPECT_THROW(makeForwardSolver(model, SolverOptions{}), std::invalid_argument);
  model = LimbModel{};
  model.material.youngs_modulus = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(makeForwardSolver(model, SolverOptions{}), std::invalid_argument);
  SolverOptions options;
  options.nodes = 1;
  EXPECT_THROW(makeForwardSolver(LimbModel{}, options), std::invalid_argument);
  LimbModel extensible;
  extensible.axial_law = AxialLaw::kExtensible;
  EXPECT_THROW(makeForwardSolver(extensible, SolverOptions{}, SolverKind::kShooting), std::invalid_argument);
}
