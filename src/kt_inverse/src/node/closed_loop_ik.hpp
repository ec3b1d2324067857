// The inverse kinematics kt_inverse_node runs when ~refine is on: a TensionPredictor that is exact on its limb
// model and closes the loop on the measured tip. ROS-free; the executor (waypoint_executor.hpp) drives it like the
// learned models, which it wraps:
// - the first call for a goal r_d runs the learned model from the measured state (its answer is only the warm
//   start) and refines it on the IK model (TipRefiner: the model tip reaches r_d, or the nearest reachable tip);
// - a further call for the same r_d is a correction step: the executor calls again only once the measured state
//   answers the last command and the tip is still off the goal, so the state's tip r is the limb's response to
//   that command. ClosedLoopCorrector turns it into the next command (a secant Gauss-Newton step on the pair
//   differences, started from the IK model's Jacobian at the first command: two forward solves, made at the first
//   correction, off the latency path of the first command); the learned model
//   is not stepped again (its history holds one step per goal). One forward solve gives the model's tip of each
//   corrected command, for the report.
// A goal sent twice in a row therefore continues correcting, which is what a repeated set-point asks for.
// With tendon friction (the IK model's tendon_friction > 0) the IK model carries the friction state of the commands
// returned (each one advances it; reset() puts it back at rest, the limb's state at start-up), and:
// - a goal's first call plans with a ManeuverPlanner from that state: the single refined command, or an approach
//   maneuver (release to rest, pull past, release onto the goal) whose commands the following calls return in order,
//   one per call (each answered by a measured state, as every command is); pending() says how many are left;
// - a correction aims the IK model where the limb's tip should go: the model's tips and the limb's measured ones
//   after the same commands differ by an offset that changes slowly with the command, so the next model target is
//   t = model tip + B^-1 (goal - measured tip), B ~ d(measured tip) / d(model tip) learnt by Broyden's update from
//   the identity (the plain offset) over the goal's commands. The IK model then plans t from the state the limb is in
//   (every sliding direction and stuck profile known to it): a single command (TipRefiner), or, when no single
//   command comes close to t and the goal has the commands left (max_commands), an approach maneuver;
// - before each correction the IK model is refitted to the commands and measured tips so far (ModelAdaptation:
//   Young's modulus, and the tendon friction once the record determines it), across goals: the offset's constant
//   factor per maneuver becomes the fit's accuracy, and later goals start from the refitted model. reset() goes back
//   to the configured model.
// Why not ClosedLoopCorrector's steps in tension space: at each tendon's base tension the limb's response has a kink
// (releasing first slides only the tendon's part near the base), so its secant learns a slope the next step may not
// have, a step back does not give back its tip, and a single command's tips from a stuck state lie on a surface
// that the limb's goal may be off; the IK model knows the kinks, and with maneuvers it reaches a volume around it.
// Without friction nothing of this runs: the commands are exactly those without it (the planner is then TipRefiner).
// last() tells what the model side of the last command was (the node's kt/ik_result and markers).
#pragma once

#include "closed_loop_corrector.hpp"
#include "model_adaptation.hpp"

#include "kt_inverse/maneuver_planner.hpp"
#include "kt_inverse/tension_predictor.hpp"
#include "kt_inverse/tip_refiner.hpp"

#include <Eigen/Core>

#include <deque>
#include <memory>
#include <optional>

namespace kt_inverse {
namespace inverse_node {

/// The model side of the last command of a goal.
struct IkStep {
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();       // r_d, m
  Eigen::Vector4d tensions = Eigen::Vector4d::Zero();   // the command, N
  Eigen::Vector3d model_tip = Eigen::Vector3d::Zero();  // the IK model's tip for it, m
  RefineStatus status = RefineStatus::kSolverFailed;    // of the goal's refinement (its first command)
  bool reachable = false;                               // the goal is reachable on the model
  double nearest_distance = 0.0;  // m, the smallest |model tip - goal| of this goal's commands (see predict)
  int corrections = 0;            // commands of this goal after its first (maneuvers' included)
  int maneuvers = 0;              // approach maneuvers planned for this goal (first plan and re-plans)
  int pending = 0;                // commands of the goal's plan not yet returned
};

class ClosedLoopIk : public TensionPredictor {
 public:
  /// Throws std::invalid_argument for a null guess, an invalid model / solver / refiner / feedback / maneuver set or
  /// max_commands below 1. max_commands (with friction): the commands a goal may use, a re-plan's included (the
  /// first plan's are sent whatever their number).
  ClosedLoopIk(std::unique_ptr<TensionPredictor> guess, const kt_cosserat_sim::LimbModel& model,
               const kt_cosserat_sim::SolverOptions& solver, const RefinerOptions& refiner,
               const FeedbackOptions& feedback, const ManeuverOptions& maneuvers = ManeuverOptions{},
               int max_commands = 10, const AdaptationOptions& adaptation = AdaptationOptions{});

  ModelKind kind() const override { return guess_->kind(); }
  /// Resets the learned model's history, the corrector's mismatch estimate, the goal and the IK model's friction state
  /// (to rest).
  void reset() override;
  /// See the file comment. Throws std::invalid_argument for a non-finite input (nothing changes then), what the
  /// learned model throws, and std::runtime_error when the IK model cannot be solved. Every model tip is
  /// reachable, so a goal's nearest distance is at most that of the closest of them: a correction of an unreachable
  /// goal may find a closer one than the goal's refinement did.
  Eigen::Vector4d predict(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) override;

  const std::optional<IkStep>& last() const { return last_; }
  /// The redundancy objective of the goals from now on (ManeuverPlanner::setRedundancy; throws what it throws).
  void setRedundancy(Redundancy redundancy, double pretension);
  /// The IK model the commands are planned on: the configured one, or its refit (ModelAdaptation).
  const kt_cosserat_sim::LimbModel& model() const { return model_; }
  /// Commands of the current goal's plan still to be returned (an approach maneuver under way): the goal must not
  /// end on its step count before they are sent.
  int pending() const { return static_cast<int>(pending_.size()); }
  /// The IK model's friction state after the commands returned so far (at rest after construction and reset()).
  const kt_cosserat_sim::FrictionState& frictionState() const { return friction_; }
  /// Continues from `state` (another ClosedLoopIk's, whose settings this one replaces while the limb runs).
  void setFrictionState(const kt_cosserat_sim::FrictionState& state) { friction_ = state; }
  /// The planner starts from `maneuvers` (ManeuverPlanner::learn on the IK model: its problem is returned and nothing
  /// changes when it refuses them), in place of what it has solved so far; they are also the start of the planner
  /// made again for the configured IK model after a refit (reset()). A refit's planner starts without.
  std::optional<std::string> setExperience(const std::vector<SolvedManeuver>& maneuvers);
  /// The planner's solved maneuvers, oldest first (ManeuverPlanner::experience).
  std::vector<SolvedManeuver> experience() const { return planner_.experience(); }

 private:
  // Tension step of the Jacobian's finite differences, N (tip steps of 0.05 to 0.15 mm, far above the solver's
  // 1e-9 m noise, small against the surface's curvature).
  static constexpr double kJacobianStep = 1e-3;
  // With friction: a model tip that moved less than this (m) gives no secant (noise); B's singular values are kept
  // within [kMinSecantGain, kMaxSecantGain] (a limb that responds five times more, or less, than its model is not a
  // mismatch to learn); a correction's single command that leaves its model tip farther than kSingleCommandMiss times
  // the measured error from the target gives way to a maneuver (chosen by measurement, inverse_node.md).
  static constexpr double kMinSecantMove = 1e-6;
  static constexpr double kMinSecantGain = 0.2;
  static constexpr double kMaxSecantGain = 5.0;
  static constexpr double kSingleCommandMiss = 0.2;
  IkStep first(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d);
  IkStep correction(const Eigen::Vector3d& r);
  // With friction: the correction on the last command's piece, or a re-plan (file comment).
  IkStep frictionCorrection(const Eigen::Vector3d& r);
  // The plan's commands queued; false for a plan that failed.
  void queue(const RefineResult& plan);
  // The next queued command returned: the IK model's tip for it from friction_, which it advances.
  IkStep sendPending(IkStep step);

  // d tip / d (T1 - T3, T2 - T4) of the IK model at `at` (its tip `tip`, the command that left friction_), by forward
  // differences from friction_.
  TipJacobian modelJacobian(const Eigen::Vector4d& at, const Eigen::Vector3d& tip);
  // The co-contraction per pair that the redundancy resolution asks for near the command T.
  Eigen::Vector2d coContraction(const Eigen::Vector4d& T) const;

  std::unique_ptr<TensionPredictor> guess_;
  // Replaces the IK model by its refit to the record (nothing when there is none): the planner and the friction state
  // follow, and the goal's offset estimate starts again; the last command's tip on the new model goes into `step`.
  void adapt(IkStep& step);
  // planner_'s refiner (the planner is replaced by a refit).
  TipRefiner& refiner() { return planner_.refiner(); }
  const TipRefiner& refiner() const { return planner_.refiner(); }

  kt_cosserat_sim::LimbModel model_;  // the IK model in use (configured_model_ or its refit)
  kt_cosserat_sim::LimbModel configured_model_;
  bool adapted_ = false;  // model_ is a refit
  kt_cosserat_sim::SolverOptions solver_;
  RefinerOptions refiner_options_;  // with the redundancy of setRedundancy
  ManeuverOptions maneuver_options_;
  std::vector<SolvedManeuver> experience_;  // setExperience's, for the configured IK model's planner
  ManeuverPlanner planner_;                 // TipRefiner's answers without friction
  ModelAdaptation adaptation_;
  ClosedLoopCorrector corrector_;
  bool friction_on_;  // the IK model has tendon friction
  int max_commands_;
  std::deque<Eigen::Vector4d> pending_;  // the plan's commands not yet returned
  // With friction, the goal's B ~ d(measured tip) / d(model tip) (Broyden, from I) and the last pair it was updated
  // from.
  Eigen::Matrix3d secant_ = Eigen::Matrix3d::Identity();
  std::optional<Eigen::Vector3d> secant_model_;
  Eigen::Vector3d secant_measured_ = Eigen::Vector3d::Zero();
  std::optional<IkStep> last_;
  kt_cosserat_sim::FrictionState friction_;  // of the IK model, after the commands returned
};

}  // namespace inverse_node
}  // namespace kt_inverse
