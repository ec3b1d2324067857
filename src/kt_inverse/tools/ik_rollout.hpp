// The closed loop of the paper's evaluation (section V) and of kt_ik: the model predicts T_d from the current
// state s(n) = [r(n), T(n)] and the goal r_d(n); T_d is clamped into [0, max_tension]; optionally the TipRefiner
// makes it exact on the model (T_d its warm start, T(n) the previous command); the simulator applies the result;
// the applied tensions and the simulator's tip become the next state. With tendon friction the simulator's friction
// state (sliding directions, base tensions, tension profiles) is carried from step to step as well, and the refiner
// works from it.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/model_flags.hpp"
#include "kt_inverse/maneuver_planner.hpp"
#include "kt_inverse/tension_predictor.hpp"
#include "kt_inverse/tip_refiner.hpp"

namespace kt_inverse {

struct RolloutStep {
  bool solved = false;
  /// The model refused the step (TensionPredictor::predict threw: an input beyond the model's range or not finite, a
  /// non-finite output): nothing was refined or simulated (solved = false).
  bool refused = false;
  /// Why the step gave no shape (solved = false): the refusal, or the simulator's failure. The state is then unchanged.
  std::string problem;
  /// The model's T_d (N), before clamping; NaN when the model refused the step.
  Eigen::Vector4d predicted = Eigen::Vector4d::Constant(NAN);
  /// The applied tensions (N): T_d clamped, or the refiner's; NaN when refused.
  Eigen::Vector4d tensions = Eigen::Vector4d::Constant(NAN);
  Eigen::Vector3d tip;  ///< the simulator's tip (m, limb_base); the previous one when the step gave no shape
  /// With refinement: the refiner's answer (reachable, nearest tip, distance, work) and its time (µs). With tendon
  /// friction and maneuvers on, refined->approach holds the commands applied before `tensions`.
  std::optional<RefineResult> refined;
  /// The simulator's tip after each command of refined->approach, in order.
  std::vector<Eigen::Vector3d> approach_tips;
  double refine_us = 0.0;
};

class IkRollout {
 public:
  /// Throws std::invalid_argument for an invalid model (ModelFlags::validate) or refiner options and
  /// std::runtime_error when the simulator cannot solve the rest state. With `refine` set, every step is refined on
  /// the same limb model as the simulator's.
  /// With tendon friction the refinement plans approach maneuvers (ManeuverPlanner) unless `maneuvers.enabled` is
  /// false; the simulator then applies every command of a maneuver in order (the model sees the last).
  IkRollout(std::unique_ptr<TensionPredictor> predictor, const kt_cosserat_sim::cli::ModelFlags& flags,
            const std::optional<RefinerOptions>& refine = std::nullopt,
            const ManeuverOptions& maneuvers = ManeuverOptions{});

  /// Switches the refinement given to the constructor off or back on (std::logic_error when none was given).
  void setRefining(bool on);
  /// Back to the rest state: tensions 0, the rest tip, the model's history cleared, the friction state at rest
  /// (FrictionState{}).
  void reset();
  /// One waypoint. The refinement starts from the simulator's friction state, and the simulator's solve advances it.
  /// A refused step (RolloutStep::refused: a goal the model does not accept, e.g. not finite or 1e7 m away) changes
  /// nothing: the steps after it give exactly what they would have given without it. A step the simulator cannot
  /// solve leaves the state and the friction state as they were (the model's history has seen it).
  RolloutStep step(const Eigen::Vector3d& goal);

  const Eigen::Vector3d& tip() const { return tip_; }
  const Eigen::Vector4d& tensions() const { return tensions_; }
  const Eigen::Vector3d& restTip() const { return rest_tip_; }
  /// The simulator's friction state: the one the next step's command is applied from.
  const kt_cosserat_sim::FrictionState& frictionState() const { return solver_->frictionState(); }
  double limbLength() const { return length_; }
  bool refines() const { return refiner_.has_value() && refining_; }
  /// The refinement's options (the constructor's; RefinerOptions{} without refinement).
  const RefinerOptions& refinerOptions() const { return refiner_options_; }
  TensionPredictor& predictor() { return *predictor_; }
  /// The refinement's planner (its experience: ManeuverPlanner::learn, experience()); null without refinement.
  ManeuverPlanner* planner() { return refiner_ ? &*refiner_ : nullptr; }

 private:
  std::unique_ptr<TensionPredictor> predictor_;
  std::unique_ptr<kt_cosserat_sim::ForwardSolver> solver_;
  std::optional<ManeuverPlanner> refiner_;
  RefinerOptions refiner_options_;
  bool refining_ = true;
  double max_tension_;
  double length_;
  Eigen::Vector3d rest_tip_, tip_;
  Eigen::Vector4d tensions_;
};

}  // namespace kt_inverse
