// kt_inverse_node's ReachTip action server (actionlib's ActionServer on the node's callback queue, no thread of its
// own): every goal that arrives is accepted in arrival order (SimpleActionServer recalls, without a result, a goal
// stamped before one it has, which concurrent clients hit), numbered (a request tag of the waypoint executor) and
// handed to the node; a new goal or a cancel first preempts the running goal through the node, which ends its waypoint
// and answers with finish(). The rules of what the goals do are the node's (inverse_node.cpp, inverse_node.md).
#pragma once

#include <actionlib/server/action_server.h>
#include <kt_msgs/IkResult.h>
#include <kt_msgs/ReachTipAction.h>
#include <ros/node_handle.h>

#include <cstdint>
#include <functional>
#include <string>

namespace kt_inverse {
namespace inverse_node {

class ReachTipServer {
 public:
  /// A goal accepted, numbered `request` (from 1): the node runs it or answers it at once (finish()).
  using Start = std::function<void(const kt_msgs::ReachTipGoal& goal, std::uint64_t request)>;
  /// The running goal `request` is to end now (why: "cancelled", "preempted by a newer reach_tip goal"): the node
  /// ends its waypoint and calls finish() with status PREEMPTED.
  using Preempt = std::function<void(std::uint64_t request, const std::string& why)>;

  /// Serves action `name`, resolved in `nh`'s namespace.
  ReachTipServer(ros::NodeHandle& nh, const std::string& name, Start start, Preempt preempt);

  /// The request of the running goal; 0 when none runs.
  std::uint64_t active() const { return active_; }
  /// The running goal's feedback; nothing unless `request` is the running goal.
  void feedback(std::uint64_t request, const kt_msgs::ReachTipFeedback& feedback);
  /// Ends goal `request` with the action result of its kt/ik_result `result` (reachTipResult): succeeded when
  /// REACHED, preempted when PREEMPTED, aborted otherwise. Nothing unless `request` is the running goal.
  void finish(std::uint64_t request, const kt_msgs::IkResult& result);

 private:
  using Server = actionlib::ActionServer<kt_msgs::ReachTipAction>;
  void onGoal(Server::GoalHandle goal);
  void onCancel(Server::GoalHandle goal);
  // Preempts the running goal through the node; answers it here if the node did not.
  void preemptRunning(const std::string& why);

  Server server_;
  Start start_;
  Preempt preempt_;
  Server::GoalHandle current_;
  std::uint64_t active_ = 0, last_ = 0;
};

}  // namespace inverse_node
}  // namespace kt_inverse
