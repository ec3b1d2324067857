// kt/ik_result of kt_inverse_node: the outcome of one waypoint as a kt_msgs/IkResult. Message types only (no node
// handle), so it is tested without a master.
#pragma once

#include "closed_loop_ik.hpp"
#include "waypoint_executor.hpp"

#include <kt_msgs/IkResult.h>
#include <std_msgs/Header.h>
#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>

namespace kt_inverse {
namespace inverse_node {

/// One ended waypoint: what the executor reports, the last command, the model side (nullopt with ~refine off) and
/// the tip measured last.
struct WaypointOutcome {
  Waypoint waypoint;
  int steps = 0;                                      // commands it got
  Eigen::Vector4d tension = Eigen::Vector4d::Zero();  // the last command, N
  std::optional<IkStep> model;                        // the IK model's side of the last command
  Eigen::Vector3d measured_tip = Eigen::Vector3d::Zero();
  std::optional<std::string> failure;    // the model step failed: why
  std::optional<std::string> preempted;  // ended early (a ReachTip goal cancelled or preempted): why
};

/// The result message (header: the goal's stamp, `frame`). status: FAILED for a failure; PREEMPTED when preempted;
/// REACHED when the measured tip is within `tolerance` (m) of the goal; otherwise UNREACHABLE when the model does not
/// reach the goal, else NOT_REACHED. message: the reason for anything but REACHED.
kt_msgs::IkResult makeIkResult(const WaypointOutcome& outcome, double tolerance, const std::string& frame);

/// The result of a request refused before any command (a goal_path refused whole, a goal before the first limb
/// state, a refused ReachTip goal): status REJECTED, `why` as the message, header stamp `stamp_ns`, the goal, the
/// tips, the error and the nearest distance NaN, no command (steps 0, tensions 0).
kt_msgs::IkResult makeRejectedResult(const std::string& why, std::int64_t stamp_ns, const std::string& frame);

}  // namespace inverse_node
}  // namespace kt_inverse
