#include "reach_tip_server.hpp"

#include "reach_tip_action.hpp"

#include <utility>

namespace kt_inverse {
namespace inverse_node {

ReachTipServer::ReachTipServer(ros::NodeHandle& nh, const std::string& name, Start start, Preempt preempt)
    : server_(nh, name, false), start_(std::move(start)), preempt_(std::move(preempt)) {
  server_.registerGoalCallback([this] { onGoal(); });
  server_.registerPreemptCallback([this] { onPreempt(); });
  server_.start();
}

void ReachTipServer::onGoal() {
  // A goal that was running has been preempted already (SimpleActionServer calls onPreempt first).
  const kt_msgs::ReachTipGoal::ConstPtr goal = server_.acceptNewGoal();
  active_ = ++last_;
  start_(*goal, active_);
}

void ReachTipServer::onPreempt() {
  if (active_ == 0 || !server_.isActive()) return;
  const std::uint64_t request = active_;
  preempt_(request, server_.isNewGoalAvailable() ? "preempted by a newer reach_tip goal" : "cancelled");
  if (active_ != request) return;
  // The node knew no waypoint of it (it cannot happen while the node answers every goal): still a result.
  kt_msgs::ReachTipResult result;
  result.status = kt_msgs::ReachTipResult::PREEMPTED;
  result.message = "cancelled before it ran";
  active_ = 0;
  server_.setPreempted(result, result.message);
}

void ReachTipServer::feedback(std::uint64_t request, const kt_msgs::ReachTipFeedback& feedback) {
  if (request != 0 && request == active_) server_.publishFeedback(feedback);
}

void ReachTipServer::finish(std::uint64_t request, const kt_msgs::IkResult& result) {
  if (request == 0 || request != active_) return;
  active_ = 0;
  const kt_msgs::ReachTipResult action_result = reachTipResult(result);
  switch (result.status) {
    case kt_msgs::IkResult::REACHED: return server_.setSucceeded(action_result, "reached");
    case kt_msgs::IkResult::PREEMPTED: return server_.setPreempted(action_result, result.message);
    default: return server_.setAborted(action_result, result.message);
  }
}

}  // namespace inverse_node
}  // namespace kt_inverse
