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
  // With tendon friction (LimbModel::tendon_friction > 0) the shape also depends on the history: the solve slides
  // each tendon as nextFrictionState(frictionState(), tensions) says, sticks it where the previous profile holds
  // (tendon_friction.hpp) and, when it converges, keeps that state with the new profile as the friction state.
  // Invalid tensions (non-finite, negative, above the model's max_tension) give status kInvalidInput with the tendon
  // named and leave the warm start and the friction state untouched; so does a failed solve.
  RodSolution solve(const Tensions& tensions);
  // The next solve starts from the straight rod. The friction state is not reset: it is the limb's, not the solver's.
  virtual void resetWarmStart() = 0;

  // The friction state the next solve starts from: initially every tendon pulled at zero tension (the limb at rest).
  // A caller that replays or branches a history (a new episode, a restored node, a trial solve) saves and sets it;
  // the profile comes with it. Without friction it is still kept but changes nothing (and has no profile).
  // setFrictionState throws std::invalid_argument for a profile that is not empty and not one of profilePoints()
  // finite, non-negative tensions.
  const FrictionState& frictionState() const { return friction_state_; }
  void setFrictionState(const FrictionState& state);
  // How many points a recorded friction profile has (the solver's grid; 0: this solver records none).
  std::size_t profilePoints() const { return profile_points_; }
  // The equilibrium residual (N m) at which the next solves stop, SolverOptions::tolerance's meaning: a search may
  // solve loosely and then solve its answer again at the limb's tolerance, from the warm start its loose solve left.
  // Throws std::invalid_argument, changing nothing, for a tolerance that validate(SolverOptions) refuses.
  void setTolerance(double tolerance);

 protected:
  ForwardSolver(double max_tension, std::size_t profile_points)
      : max_tension_(max_tension), profile_points_(profile_points) {}
  // Solves for tensions already validated from the friction state `previous`, with each tendon sliding as
  // `next.sliding` says; a converged solve with friction stores its tension profile in `next.profile`.
  virtual RodSolution solveValid(const Tensions& tensions, const FrictionState& previous, FrictionState& next) = 0;
  // Sets a tolerance already validated.
  virtual void applyTolerance(double tolerance) = 0;

 private:
  double max_tension_;
  std::size_t profile_points_;
  FrictionState friction_state_;
};

// Throws std::invalid_argument when the model or the options are invalid.
std::unique_ptr<ForwardSolver> makeForwardSolver(const LimbModel& model, const SolverOptions& options,
                                                 SolverKind kind = SolverKind::kTwoStage);

}  // namespace kt_cosserat_sim
