// kt_inverse_node's ReachTip action (kt_msgs/ReachTip.action) without a node handle: a goal's options checked and
// resolved, and the action's result made from the waypoint's kt/ik_result (the same numbers), so both are tested
// without a master. The server itself is in inverse_node.cpp.
#pragma once

#include "kt_inverse/tip_refiner.hpp"

#include <kt_msgs/IkResult.h>
#include <kt_msgs/ReachTipAction.h>

#include <optional>
#include <string>

namespace kt_inverse {
namespace inverse_node {

/// The most commands a ReachTip goal may ask for (max_commands).
constexpr int kMaxReachTipCommands = 1000;

/// A ReachTip goal's own settings; 0 / nothing: the node's.
struct ReachTipOptions {
  double tolerance = 0.0;                 // m
  int max_commands = 0;                   // commands
  std::optional<RefinerOptions> refiner;  // the redundancy objective (redundancy and pretension)
};

/// The goal's tolerance, max_commands and redundancy resolved against the node's refiner options (`node_refiner`,
/// its max tension `max_tension`; `refine`: whether the node refines at all). Sets `problem` and returns nothing for
/// a tolerance that is negative or not finite, max_commands outside [0, kMaxReachTipCommands], a redundancy string
/// parseRedundancy refuses or whose pretension is outside [0, max_tension], or a redundancy with ~refine off.
std::optional<ReachTipOptions> reachTipOptions(const kt_msgs::ReachTipGoal& goal, const RefinerOptions& node_refiner,
                                               double max_tension, bool refine, std::string& problem);

/// The action's result for the waypoint's kt/ik_result `r`: its status, message, measured tip (final_tip), error,
/// reachable, nearest distance, last command, commands (steps), maneuver and maneuvers.
kt_msgs::ReachTipResult reachTipResult(const kt_msgs::IkResult& r);

}  // namespace inverse_node
}  // namespace kt_inverse
