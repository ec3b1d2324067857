// A uniform cylinder with tendons at a constant offset and no gravity bends into a constant-curvature arc:
// the cut equilibrium gives E I kappa = T r with the tendon parallel to the backbone in the section frame.
#include "kt_cosserat_sim/forward_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace kt_cosserat_sim;

namespace {

LimbModel uniformCylinder() {
  LimbModel model;
  model.geometry.tip_diameter = model.geometry.base_diameter;
  model.geometry.tendon_offset_tip = model.geometry.tendon_offset_base;
  model.environment.gravity = 0.0;
  return model;
}

void expectRelativeNear(double expected, double actual, double relative) {
  EXPECT_NEAR(expected, actual, relative * std::max(1.0, std::abs(expected))) << "expected " << expected;
}

}  // namespace

class AnalyticArc : public ::testing::TestWithParam<std::tuple<int, double>> {};

TEST_P(AnalyticArc, MatchesClosedFormCurvatureAndTip) {
  const auto [tendon, tension] = GetParam();
  const LimbModel model = uniformCylinder();
  auto solver = makeForwardSolver(model, SolverOptions{});
  Tensions T = Tensions::Zero();
  T(tendon) = tension;
  const RodSolution solution = solver->solve(T);
  ASSERT_TRUE(solution.converged) << solution.message;

  const double radius = 0.5 * model.geometry.base_diameter;
  const double EI = model.material.youngs_modulus * M_PI * std::pow(radius, 4) / 4.0;
  const double r = model.geometry.tendon_offset_base;
  const double kappa = tension * r / EI;
  const double L = model.geometry.length;
  // In the bending plane: along the rest axis x and toward the tendon.
  const double axial = std::sin(kappa * L) / kappa;
  const double lateral = (1.0 - std::cos(kappa * L)) / kappa;

  for (const Eigen::Vector3d& u : solution.u) {
    EXPECT_NEAR(kappa, u.norm(), 1e-9 * kappa);
    EXPECT_NEAR(0.0, u.z(), 1e-12 * kappa);  // no torsion
  }
  const Eigen::Vector3d tip = solution.tipPosition();
  const double angle = model.geometry.tendon_angle[tendon];
  const Eigen::Vector3d expected(axial, lateral * std::cos(angle), lateral * std::sin(angle));
  for (int k = 0; k < 3; ++k) expectRelativeNear(expected(k), tip(k), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(EachTendon, AnalyticArc,
                         ::testing::Combine(::testing::Values(0, 1, 2, 3), ::testing::Values(0.5, 4.0, 10.0)));
