// The linear extensible law E A epsilon_3 = n_3 (paper eq. 5): compression shortens the limb, and co-contraction
// beyond the law's range is reported as an error rather than returned as a shape.
#include "kt_cosserat_sim/forward_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace kt_cosserat_sim;

namespace {

LimbModel extensibleModel(bool gravity) {
  LimbModel model;
  model.axial_law = AxialLaw::kExtensible;
  if (!gravity) model.environment.gravity = 0.0;
  return model;
}

}  // namespace

TEST(ExtensibleLaw, TendonCompressionShortensTheStraightLimb) {
  SolverOptions fine;
  fine.nodes = 81;
  auto solver = makeForwardSolver(extensibleModel(false), fine);
  const Tensions T(1, 0, 1, 0);
  const RodSolution solution = solver->solve(T);
  ASSERT_TRUE(solution.converged) << solution.message;
  // Straight rod: the two tendons converge toward the tip at the slope r' = dr/ds, so each pulls along the axis with
  // T lambda / sqrt(lambda^2 + r'^2) and E A(s) (lambda - 1) = -2 T lambda / sqrt(lambda^2 + r'^2); the tip is at
  // int lambda ds.
  const double E = 70e3;
  const double offset_slope = (0.00325 - 0.020) / 0.6;
  double length = 0.0;
  const int steps = 20000;
  for (int k = 0; k < steps; ++k) {
    const double s = (k + 0.5) * 0.6 / steps;
    const double radius = 0.5 * (0.06 + (0.02 - 0.06) * s / 0.6);
    const double EA = E * M_PI * radius * radius;
    double lambda = 1.0;
    for (int iteration = 0; iteration < 50; ++iteration) {
      lambda = 1.0 - 2.0 * lambda / std::sqrt(lambda * lambda + offset_slope * offset_slope) / EA;
    }
    length += lambda * 0.6 / steps;
  }
  EXPECT_NEAR(length, solution.tipPosition().x(), 1e-8);
  EXPECT_LT(solution.tipPosition().x(), 0.6);
}

TEST(ExtensibleLaw, CoContractionBeyondTheLawsRangeIsAnError) {
  for (bool gravity : {false, true}) {
    auto solver = makeForwardSolver(extensibleModel(gravity), SolverOptions{});
    const RodSolution solution = solver->solve(Tensions(10, 10, 10, 10));
    EXPECT_FALSE(solution.converged);
    EXPECT_EQ(SolveStatus::kExtensibleLawInvalid, solution.status);
    EXPECT_NE(std::string::npos, solution.message.find("epsilon_3")) << solution.message;
    EXPECT_TRUE(solution.p.empty()) << "no shape may be returned";
    // The solver recovers for a valid command afterwards.
    const RodSolution next = solver->solve(Tensions(1, 0, 0, 0));
    EXPECT_TRUE(next.converged) << next.message;
  }
}

TEST(ExtensibleLaw, BendingCloseToTheInextensibleShape) {
  LimbModel inextensible;
  inextensible.environment.gravity = 0.0;
  auto a = makeForwardSolver(extensibleModel(false), SolverOptions{});
  auto b = makeForwardSolver(inextensible, SolverOptions{});
  const RodSolution ext = a->solve(Tensions(1, 0, 0, 0));
  const RodSolution inext = b->solve(Tensions(1, 0, 0, 0));
  ASSERT_TRUE(ext.converged && inext.converged);
  const double difference = (ext.tipPosition() - inext.tipPosition()).norm();
  EXPECT_GT(difference, 1e-4);  // 1 N compresses the 20 mm tip by about 4.5 %
  EXPECT_LT(difference, 0.05);
}
