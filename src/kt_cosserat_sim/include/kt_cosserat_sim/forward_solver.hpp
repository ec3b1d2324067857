// Forward kinematics of the limb: tendon tensions in, steady-state shape out.
#pragma once

#include "kt_cosserat_sim/limb_parameters.hpp"
#include "kt_cosserat_sim/rod_solution.hpp"

#include <memory>
#include <string>

namespace kt_cosserat_sim {

enum class SolverKind {
  kTwoStage,  // the paper's scheme: strains tip to base, positions base to tip, iterated for gravity
  kShooting,  // Rucker & Webster's boundary-value problem solved by shooting from the base (verification path)
};

class ForwardSolver {
 public:
  virtual ~ForwardSolver() = default;
  // Solves for `tensions`, warm-starting from the previous converged solution (episodes are sequential).
  // Invalid tensions give status kInvalidInput and leave the warm start untouched.
  virtual RodSolution solve(const Tensions& tensions) = 0;
  // The next solve starts from the straight rod.
  virtual void resetWarmStart() = 0;
};

// Throws std::invalid_argument when the model or the options are invalid.
std::unique_ptr<ForwardSolver> makeForwardSolver(const LimbModel& model, const SolverOptions& options,
                                                 SolverKind kind = SolverKind::kTwoStage);

}  // namespace kt_cosserat_sim
