#include "kt_cosserat_sim/forward_solver.hpp"

#include "kt_cosserat_sim/shooting_solver.hpp"
#include "kt_cosserat_sim/two_stage_solver.hpp"

#include <sstream>
#include <stdexcept>
#include <utility>

namespace kt_cosserat_sim {

RodSolution ForwardSolver::solve(const Tensions& tensions) {
  if (auto problem = validateTensions(tensions, max_tension_)) {
    RodSolution rejected;
    rejected.status = SolveStatus::kInvalidInput;
    rejected.tensions = tensions;
    rejected.message = *problem;
    return rejected;
  }
  FrictionState next = nextFrictionState(friction_state_, tensions);
  RodSolution solution = solveValid(tensions, friction_state_, next);
  if (solution.converged) friction_state_ = std::move(next);
  return solution;
}

void ForwardSolver::setFrictionState(const FrictionState& state) {
  const std::size_t points = state.profile.size();
  if (points != 0 && points != profile_points_) {
    std::ostringstream out;
    out << "friction state: the tension profile has " << points << " points, this solver's grid " << profile_points_
        << (profile_points_ == 0 ? " (it records no profile)" : "");
    throw std::invalid_argument(out.str());
  }
  for (std::size_t j = 0; j < points; ++j) {
    if (!state.profile[j].allFinite() || (state.profile[j].array() < 0.0).any()) {
      std::ostringstream out;
      out << "friction state: the tension profile at point " << j << " is not finite and non-negative ("
          << state.profile[j].transpose() << ")";
      throw std::invalid_argument(out.str());
    }
  }
  friction_state_ = state;
}

void ForwardSolver::setTolerance(double tolerance) {
  SolverOptions options;
  options.tolerance = tolerance;
  if (auto problem = validate(options)) throw std::invalid_argument("solver " + *problem);
  applyTolerance(tolerance);
}

std::unique_ptr<ForwardSolver> makeForwardSolver(const LimbModel& model, const SolverOptions& options,
                                                 SolverKind kind) {
  if (kind == SolverKind::kShooting) return std::make_unique<ShootingSolver>(model, options);
  return std::make_unique<TwoStageSolver>(model, options);
}

}  // namespace kt_cosserat_sim
