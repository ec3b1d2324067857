#include "inverse_node_reconfigure.hpp"

#include <ros/console.h>

#include <utility>

namespace kt_inverse {
namespace inverse_node {
namespace {

InverseNodeConfig toConfig(const LiveSettings& s) {
  InverseNodeConfig c;
  c.tolerance = s.tolerance;
  c.steps_per_waypoint = s.steps_per_waypoint;
  c.refine = s.refine;
  c.redundancy = s.redundancy;
  c.pretension = s.pretension;
  c.feedback_gain = s.feedback_gain;
  c.feedback_max_step = s.feedback_max_step;
  return c;
}

LiveSettings fromConfig(const InverseNodeConfig& c) {
  LiveSettings s;
  s.tolerance = c.tolerance;
  s.steps_per_waypoint = c.steps_per_waypoint;
  s.refine = c.refine;
  s.redundancy = c.redundancy;
  s.pretension = c.pretension;
  s.feedback_gain = c.feedback_gain;
  s.feedback_max_step = c.feedback_max_step;
  return s;
}

std::string joined(const std::vector<std::string>& parts) {
  std::string out;
  for (const std::string& part : parts) out += (out.empty() ? "" : "; ") + part;
  return out;
}

}  // namespace

InverseNodeReconfigure::InverseNodeReconfigure(const ros::NodeHandle& private_nh, const InverseNodeParameters& current,
                                               Accept accept)
    : private_nh_(private_nh), current_(current), accept_(std::move(accept)), server_(mutex_, private_nh) {
  // The server read the cfg's names from the parameter server and clamped them; the node's loaded set wins, as the
  // default ("reset to defaults") too.
  const InverseNodeConfig loaded = toConfig(liveSettings(current_));
  server_.setConfigDefault(loaded);
  server_.updateConfig(loaded);
  server_.setCallback([this](InverseNodeConfig& config, std::uint32_t level) { onRequest(config, level); });
}

void InverseNodeReconfigure::onRequest(InverseNodeConfig& config, std::uint32_t) {
  LiveChange change = applyLiveSettings(current_, fromConfig(config));
  if (!change.refused && change.changes.empty()) return;  // the first call (setCallback), or nothing changed
  if (!change.refused) change.refused = accept_(change.parameters);
  if (change.refused) {
    last_ = "refused: " + *change.refused;
    ROS_WARN("kt_inverse_node: live parameters refused, the previous values are kept: %s", change.refused->c_str());
    config = toConfig(liveSettings(current_));  // what the server publishes and writes back to the parameters
    return;
  }
  current_ = change.parameters;
  last_ = joined(change.changes);
  // The cfg's flat names are the parameters' own except for the feedback gains, kept in step here.
  private_nh_.setParam("feedback/gain", current_.feedback.gain);
  private_nh_.setParam("feedback/max_step", current_.feedback.max_step);
  ROS_INFO("kt_inverse_node: live parameters: %s (from the next waypoint on)", last_.c_str());
}

}  // namespace inverse_node
}  // namespace kt_inverse
