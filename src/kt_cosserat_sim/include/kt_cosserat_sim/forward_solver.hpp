// Forward kinematics of the limb: tendon tensions in, steady-state shape out.
#pragma once

#include "kt_cosserat_sim/limb_parameters.hpp"
#include "kt_cosserat_sim/rod_solution.hpp"
#include "kt_cosserat_sim/tendon_friction.hpp"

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
  // With tendon friction (LimbModel::tendon_friction > 0) the shape also depends on the history: the solve uses
  // nextFrictionState(frictionState(), tensions) and, when it converges, keeps it as the new friction state.
  // Invalid tensions (non-finite, negative, above the model's max_tension) give status kInvalidInput with the tendon
  // named and leave the warm start and the friction state untouched; so does a failed solve.
  RodSolution solve(const Tensions& tensions);
  // The next solve starts from the straight rod. The friction state is not reset: it is the limb's, not the solver's.
  virtual void resetWarmStart() = 0;

  // The friction state the next solve starts from: initially every tendon pulled at zero tension (the limb at rest).
  // A caller that replays or branches a history (a new episode, a restored node) sets it. Without friction it is
  // still kept but changes nothing.
  const FrictionState& frictionState() const { return friction_state_; }
  void setFrictionState(const FrictionState& state) { friction_state_ = state; }

 protected:
  explicit ForwardSolver(double max_tension) : max_tension_(max_tension) {}
  // Solves for tensions already validated, with each tendon sliding as `sliding` says.
  virtual RodSolution solveValid(const Tensions& tensions, const SlidingDirections& sliding) = 0;

 private:
  double max_tension_;
  FrictionState friction_state_;
};

// Throws std::invalid_argument when the model or the options are invalid.
std::unique_ptr<ForwardSolver> makeForwardSolver(const LimbModel& model, const SolverOptions& options,
                                                 SolverKind kind = SolverKind::kTwoStage);

}  // namespace kt_cosserat_sim
