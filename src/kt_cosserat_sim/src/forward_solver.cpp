#include "kt_cosserat_sim/forward_solver.hpp"

#include "kt_cosserat_sim/shooting_solver.hpp"
#include "kt_cosserat_sim/two_stage_solver.hpp"

namespace kt_cosserat_sim {

RodSolution ForwardSolver::solve(const Tensions& tensions) {
  if (auto problem = validateTensions(tensions, max_tension_)) {
    RodSolution rejected;
    rejected.status = SolveStatus::kInvalidInput;
    rejected.tensions = tensions;
    rejected.message = *problem;
    return rejected;
  }
  const FrictionState next = nextFrictionState(friction_state_, tensions);
  RodSolution solution = solveValid(tensions, next.sliding);
  if (solution.converged) friction_state_ = next;
  return solution;
}

std::unique_ptr<ForwardSolver> makeForwardSolver(const LimbModel& model, const SolverOptions& options,
                                                 SolverKind kind) {
  if (kind == SolverKind::kShooting) return std::make_unique<ShootingSolver>(model, options);
  return std::make_unique<TwoStageSolver>(model, options);
}

}  // namespace kt_cosserat_sim
