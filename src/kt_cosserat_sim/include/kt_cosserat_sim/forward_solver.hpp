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
  // Invalid tensions (non-finite, negative, above the model's max_tension) give status kInvalidInput with the tendon
  // named and leave the warm start untouched.
  RodSolution solve(const Tensions& tensions);
  // The next solve starts from the straight rod.
  virtual void resetWarmStart() = 0;

 protected:
  explicit ForwardSolver(double max_tension) : max_tension_(max_tension) {}
  // Solves for tensions already validated.
  virtual RodSolution solveValid(const Tensions& tensions) = 0;

 private:
  double max_tension_;
};

// Throws std::invalid_argument when the model or the options are invalid.
std::unique_ptr<ForwardSolver> makeForwardSolver(const LimbModel& model, const SolverOptions& options,
                                                 SolverKind kind = SolverKind::kTwoStage);

}  // namespace kt_cosserat_sim
