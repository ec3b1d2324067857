// kt_inverse_node's inverse model as a TensionPredictor whose exact-IK settings change while the node runs
// (dynamic_reconfigure): the learned model, and with ~refine a ClosedLoopIk over it on the IK model
// (closed_loop_ik.hpp) built from refine, redundancy, pretension, feedback gains and steps_per_waypoint (a goal's
// commands under friction). A new set is built when it is staged (stage(): a set ClosedLoopIk refuses is refused there,
// nothing changes) and replaces the one in use only at apply(), which the node calls before a waypoint's first step: a
// waypoint under way keeps the set it started with. The learned model is owned here and kept across sets (its history
// too); the IK model's friction state carries over from one ClosedLoopIk to the next, its online refit under friction
// (ModelAdaptation) does not: the new set starts again from the configured IK model. The planner's solved maneuvers
// (its experience, ~maneuver_experience at start-up) carry over too. ROS-free.
#pragma once

#include "closed_loop_ik.hpp"
#include "inverse_node_parameters.hpp"

#include "kt_inverse/tension_predictor.hpp"

#include <Eigen/Core>

#include <memory>
#include <optional>

namespace kt_inverse {
namespace inverse_node {

class LiveInverseModel : public TensionPredictor {
 public:
  /// `learned` (not null): the learned model; with parameters.refine a ClosedLoopIk over it, its planner started from
  /// `experience` (ClosedLoopIk::setExperience; std::invalid_argument when it refuses them). Throws what
  /// ClosedLoopIk's constructor throws.
  LiveInverseModel(std::unique_ptr<TensionPredictor> learned, const InverseNodeParameters& parameters,
                   std::vector<SolvedManeuver> experience = {});
  ~LiveInverseModel() override;

  ModelKind kind() const override { return learned_->kind(); }
  void reset() override;
  Eigen::Vector4d predict(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) override;

  /// Builds the model of `parameters` for the next apply() (a set staged before replaces it). Throws
  /// std::invalid_argument, staging nothing, when ClosedLoopIk refuses the set.
  void stage(const InverseNodeParameters& parameters);
  /// The staged set, if any, from now on, with the friction state and the solved maneuvers of the set in use (the
  /// configured experience when the set in use has a refit IK model); false when nothing was staged.
  bool apply();
  /// The ClosedLoopIk in use (refine on), or null (the learned model's raw output).
  ClosedLoopIk* closedLoop() const { return closed_loop_.get(); }

 private:
  std::unique_ptr<ClosedLoopIk> makeClosedLoop(const InverseNodeParameters& parameters);

  std::unique_ptr<TensionPredictor> learned_;
  std::vector<SolvedManeuver> experience_;               // every new set's planner starts from it
  std::unique_ptr<ClosedLoopIk> closed_loop_;            // null: refine off
  std::optional<std::unique_ptr<ClosedLoopIk>> staged_;  // a staged set; its pointer is null for refine off
};

}  // namespace inverse_node
}  // namespace kt_inverse
