// The worked tip positions of ../shared/spec/limb_model_examples.md (given to 1e-6 m, converged to about 1e-6 m).
#include "kt_cosserat_sim/forward_solver.hpp"

#include <gtest/gtest.h>

using namespace kt_cosserat_sim;

namespace {

struct WorkedExample {
  Tensions tensions;
  bool gravity;
  Eigen::Vector3d tip;
};

Tensions tensions(double t1, double t2, double t3, double t4) { return Tensions(t1, t2, t3, t4); }

const WorkedExample kExamples[] = {
    {tensions(0, 0, 0, 0), false, {0.600000, 0.000000, 0.000000}},
    {tensions(0, 0, 0, 0), true, {0.600000, 0.000000, 0.000000}},
    {tensions(1, 0, 0, 0), false, {0.542219, 0.186123, 0.000000}},
    {tensions(3, 9, 1, 4), false, {0.148502, 0.069479, 0.173676}},
    {tensions(5, 0, 0, 0), true, {0.218919, 0.206481, 0.000000}},
    {tensions(3, 9, 1, 4), true, {0.212507, 0.070823, 0.177037}},
};

}  // namespace

class WorkedExamples : public ::testing::TestWithParam<WorkedExample> {};

TEST_P(WorkedExamples, TipMatchesSpecification) {
  const WorkedExample& example = GetParam();
  LimbModel model;
  if (!example.gravity) model.environment.gravity = 0.0;
  // A fine two-stage grid: this checks the model, the discretisation has its own test.
  SolverOptions fine;
  fine.nodes = 97;
  for (SolverKind kind : {SolverKind::kTwoStage, SolverKind::kShooting}) {
    auto solver = makeForwardSolver(model, kind == SolverKind::kTwoStage ? fine : SolverOptions{}, kind);
    const RodSolution solution = solver->solve(example.tensions);
    ASSERT_TRUE(solution.converged) << solution.message;
    EXPECT_LT((solution.tipPosition() - example.tip).norm(), 2e-6)
        << "solver " << static_cast<int>(kind) << " tip " << solution.tipPosition().transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(Specification, WorkedExamples, ::testing::ValuesIn(kExamples));
