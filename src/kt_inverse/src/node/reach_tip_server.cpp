#include "reach_tip_server.hpp"

#include "reach_tip_action.hpp"

#include <utility>

namespace kt_inverse {
namespace inverse_node {

ReachTipServer::ReachTipServer(ros::NodeHandle& nh, const std::string& name, Start start, Preempt preempt)
    : server_(nh, name, false), start_(std::move(start)), preempt_(std::move(preempt)) {
  server_.registerGoalCallback([this](Server::GoalHandle goal) { onGoal(goal); });
  server_.registerCancelCallback([this](Server::GoalHandle goal) { onCancel(goal); });
  server_.start();
}

void ReachTipServer::onGoal(Server::GoalHandle goal) {
  preemptRunning("preempted by a newer reach_tip goal");
  goal.setAccepted();
  current_ = goal;
  active_ = ++last_;
  start_(*goal.getGoal(), active_);
}

void ReachTipServer::onCancel(Server::GoalHandle goal) {
  if (active_ != 0 && goal == current_) preemptRunning("cancelled");
}

void ReachTipServer::preemptRunning(const std::string& why) {
  if (active_ == 0) return;
  const std::uint64_t request = active_;
  preempt_(request, why);
  if (active_ != request) return;
  // The node knew no waypoint of it (it cannot happen while the node answers every goal): still a result.
  kt_msgs::ReachTipResult result;
  result.status = kt_msgs::ReachTipResult::PREEMPTED;
  result.message = why + " before it ran";
  active_ = 0;
  current_.setCanceled(result, result.message);
}

void ReachTipServer::feedback(std::uint64_t request, const kt_msgs::ReachTipFeedback& feedback) {
  if (request != 0 && request == active_) current_.publishFeedback(feedback);
}

void ReachTipServer::finish(std::uint64_t request, const kt_msgs::IkResult& result) {
  if (request == 0 || request != active_) return;
  active_ = 0;
  const kt_msgs::ReachTipResult action_result = reachTipResult(result);
  switch (result.status) {
    case kt_msgs::IkResult::REACHED: return current_.setSucceeded(action_result, "reached");
    case kt_msgs::IkResult::PREEMPTED: return current_.setCanceled(action_result, result.message);
    default: return current_.setAborted(action_result, result.message);
  }
}

}  // namespace inverse_node
}  // namespace kt_inverse
