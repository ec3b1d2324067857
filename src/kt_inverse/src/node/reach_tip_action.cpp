#include "reach_tip_action.hpp"

#include <cmath>
#include <sstream>

namespace kt_inverse {
namespace inverse_node {

// One status code for both messages: a client compares either with the same constants. (As ints: the two messages'
// constants are enumerators of different types.)
constexpr bool sameCode(int reach_tip, int ik_result) { return reach_tip == ik_result; }
static_assert(sameCode(kt_msgs::ReachTipResult::REACHED, kt_msgs::IkResult::REACHED) &&
                  sameCode(kt_msgs::ReachTipResult::NOT_REACHED, kt_msgs::IkResult::NOT_REACHED) &&
                  sameCode(kt_msgs::ReachTipResult::UNREACHABLE, kt_msgs::IkResult::UNREACHABLE) &&
                  sameCode(kt_msgs::ReachTipResult::FAILED, kt_msgs::IkResult::FAILED) &&
                  sameCode(kt_msgs::ReachTipResult::REJECTED, kt_msgs::IkResult::REJECTED) &&
                  sameCode(kt_msgs::ReachTipResult::PREEMPTED, kt_msgs::IkResult::PREEMPTED),
              "ReachTip's status codes are kt_msgs/IkResult's");

std::optional<ReachTipOptions> reachTipOptions(const kt_msgs::ReachTipGoal& goal, const RefinerOptions& node_refiner,
                                               double max_tension, bool refine, std::string& problem) {
  std::ostringstream out;
  if (!(goal.tolerance >= 0.0) || !std::isfinite(goal.tolerance)) {
    out << "tolerance " << goal.tolerance << " m must be finite and not negative (0: the node's)";
    problem = out.str();
    return std::nullopt;
  }
  if (goal.max_commands < 0 || goal.max_commands > kMaxReachTipCommands) {
    problem = "max_commands " + std::to_string(goal.max_commands) + " must be in [0, " +
              std::to_string(kMaxReachTipCommands) + "] (0: the node's steps_per_waypoint)";
    return std::nullopt;
  }
  ReachTipOptions options;
  options.tolerance = goal.tolerance;
  options.max_commands = goal.max_commands;
  if (goal.redundancy.empty()) return options;
  if (!refine) {
    problem = "redundancy '" + goal.redundancy + "' needs the node's ~refine (it is off)";
    return std::nullopt;
  }
  RefinerOptions refiner = node_refiner;
  std::optional<std::string> bad = parseRedundancy(goal.redundancy, refiner);
  if (!bad) bad = validate(refiner, max_tension);
  if (bad) {
    problem = "redundancy '" + goal.redundancy + "': " + *bad;
    return std::nullopt;
  }
  options.refiner = refiner;
  return options;
}

kt_msgs::ReachTipResult reachTipResult(const kt_msgs::IkResult& r) {
  kt_msgs::ReachTipResult result;
  result.status = r.status;
  result.message = r.message;
  result.final_tip = r.measured_tip;
  result.error = r.error;
  result.reachable = r.reachable;
  result.nearest_distance = r.nearest_distance;
  result.tension = r.tension;
  result.commands = r.steps;
  result.maneuver = r.maneuver;
  result.maneuvers = r.maneuvers;
  return result;
}

}  // namespace inverse_node
}  // namespace kt_inverse
