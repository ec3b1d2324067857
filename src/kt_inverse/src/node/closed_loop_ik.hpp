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
// returned (each one advances it; reset() puts it back at rest, the limb's state at start-up): the refinement, the
// model tip of a correction and the corrector's first Jacobian are taken from it. Without friction nothing changes.
// last() tells what the model side of the last command was (the node's kt/ik_result and markers).
#pragma once

#include "closed_loop_corrector.hpp"

#include "kt_inverse/tension_predictor.hpp"
#include "kt_inverse/tip_refiner.hpp"

#include <Eigen/Core>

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
  int corrections = 0;            // commands of this goal after its first
};

class ClosedLoopIk : public TensionPredictor {
 public:
  /// Throws std::invalid_argument for a null guess, an invalid model / solver / refiner / feedback set.
  ClosedLoopIk(std::unique_ptr<TensionPredictor> guess, const kt_cosserat_sim::LimbModel& model,
               const kt_cosserat_sim::SolverOptions& solver, const RefinerOptions& refiner,
               const FeedbackOptions& feedback);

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
  /// The IK model's friction state after the commands returned so far (at rest after construction and reset()).
  const kt_cosserat_sim::FrictionState& frictionState() const { return friction_; }

 private:
  // Tension step of the Jacobian's finite differences, N (tip steps of 0.05 to 0.15 mm, far above the solver's
  // 1e-9 m noise, small against the surface's curvature).
  static constexpr double kJacobianStep = 1e-3;
  IkStep first(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d);
  IkStep correction(const Eigen::Vector3d& r);
  // d tip / d (T1 - T3, T2 - T4) of the IK model at `at` (its tip `tip`, the command that left friction_), by forward
  // differences from friction_.
  TipJacobian modelJacobian(const Eigen::Vector4d& at, const Eigen::Vector3d& tip);
  // The co-contraction per pair that the redundancy resolution asks for near the command T.
  Eigen::Vector2d coContraction(const Eigen::Vector4d& T) const;

  std::unique_ptr<TensionPredictor> guess_;
  TipRefiner refiner_;
  ClosedLoopCorrector corrector_;
  std::optional<IkStep> last_;
  kt_cosserat_sim::FrictionState friction_;  // of the IK model, after the commands returned
};

}  // namespace inverse_node
}  // namespace kt_inverse
