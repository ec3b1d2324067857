#include "limb_sim_reconfigure.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/console.h>

#include <utility>

namespace kt_cosserat_sim {
namespace limb_sim {
namespace {

LimbSimConfig toConfig(const LimbSimLiveSettings& s) {
  LimbSimConfig c;
  c.publish_rate = s.publish_rate;
  c.mocap_noise_std = s.mocap_noise_std;
  return c;
}

diagnostic_msgs::KeyValue keyValue(const std::string& key, const std::string& value) {
  diagnostic_msgs::KeyValue kv;
  kv.key = key;
  kv.value = value;
  return kv;
}

}  // namespace

LimbSimReconfigure::LimbSimReconfigure(const ros::NodeHandle& private_nh, const LimbSimParameters& current,
                                       Accept accept)
    : private_nh_(private_nh), current_(current), accept_(std::move(accept)), server_(mutex_, private_nh) {
  // The server read the cfg's names from the parameter server and clamped them; the node's loaded set wins, as the
  // default ("reset to defaults") too.
  const LimbSimConfig loaded = toConfig(liveSettings(current_));
  server_.setConfigDefault(loaded);
  server_.updateConfig(loaded);
  server_.setCallback([this](LimbSimConfig& config, std::uint32_t level) { onRequest(config, level); });
  diagnostics_pub_ = private_nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  diagnostics_timer_ = private_nh_.createTimer(ros::Duration(1.0), &LimbSimReconfigure::onDiagnostics, this);
}

void LimbSimReconfigure::onRequest(LimbSimConfig& config, std::uint32_t) {
  const LimbSimLiveChange change = applyLiveSettings(current_, {config.publish_rate, config.mocap_noise_std});
  if (change.refused) {
    last_ = "refused: " + *change.refused;
    refused_ = true;
    ROS_WARN("limb_sim_node: live parameters refused, the previous values are kept: %s", change.refused->c_str());
    config = toConfig(liveSettings(current_));  // what the server publishes and writes back to the parameters
    return;
  }
  if (change.changes.empty()) return;  // the first call (setCallback), or nothing changed
  current_ = change.parameters;
  accept_(current_);
  refused_ = false;
  last_.clear();
  for (const std::string& part : change.changes) last_ += (last_.empty() ? "" : "; ") + part;
  // The cfg's flat name of ~mocap/noise_std, kept in step (a restarted node reads mocap/noise_std).
  private_nh_.setParam("mocap/noise_std", current_.mocap.noise_std);
  ROS_INFO("limb_sim_node: live parameters: %s", last_.c_str());
}

void LimbSimReconfigure::onDiagnostics(const ros::TimerEvent&) {
  diagnostic_msgs::DiagnosticStatus status;
  status.name = private_nh_.getNamespace() + ": live parameters";
  status.hardware_id = current_.base_frame;
  status.level = refused_ ? diagnostic_msgs::DiagnosticStatus::WARN : diagnostic_msgs::DiagnosticStatus::OK;
  status.message = refused_ ? "the last change was refused: " + last_ : "live parameters (dynamic_reconfigure)";
  status.values = {keyValue("publish_rate", std::to_string(current_.publish_rate)),
                   keyValue("mocap_noise_std", std::to_string(current_.mocap.noise_std)),
                   keyValue("mocap_enabled", current_.mocap.enabled ? "true" : "false"),
                   keyValue("last_reconfigure", last_)};
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time::now();
  array.status.push_back(status);
  diagnostics_pub_.publish(array);
}

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
