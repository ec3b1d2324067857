// limb_state_assembler: a real limb's sensors to the kt_msgs/LimbState that kt_inverse_node runs on. A thin ROS
// adapter: the tip from a motion-capture pose (kt/mocap/tip, geometry_msgs/PoseStamped in any frame tf2 can
// transform to base_frame at its stamp), the tensions from load cells (kt/tendon_states, sensor_msgs/JointState,
// effort by tendon name; or kt/tendon_forces, kt_msgs/TendonForces), paired by approximate time
// (tip_tension_pairing.hpp) into kt/limb_state in base_frame. The checks, staleness and health are
// limb_state_assembler.cpp, the parameters assembler_parameters.cpp; docs/real_limb.md describes the whole path.
#include "assembler_parameters.hpp"
#include "limb_state_assembler.hpp"
#include "tip_tension_pairing.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <boost/make_shared.hpp>

#include <cstdint>
#include <exception>
#include <string>

namespace kt_bringup {
namespace sensors {
namespace {

// Named "<the node's resolved name>: sensor inputs": limbs in namespaces of their own report apart.
constexpr const char* kDiagnosticName = ": sensor inputs";

std::int64_t ns(const ros::Time& t) { return static_cast<std::int64_t>(t.toNSec()); }
std::int64_t nowNs() { return ns(ros::Time::now()); }

class AssemblerNode {
 public:
  AssemblerNode(ros::NodeHandle& nh, const AssemblerParameters& params)
      : params_(params),
        assembler_(params.options),
        pairing_(params.queue_size, params.options.max_interval,
                 [this](const geometry_msgs::PoseStamped& tip, const kt_msgs::TendonForces& tensions) {
                   onPair(tip, tensions);
                 }),
        tf_listener_(tf_buffer_) {
    state_pub_ = nh.advertise<kt_msgs::LimbState>("kt/limb_state", 10);
    diagnostics_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    tip_sub_ = nh.subscribe("kt/mocap/tip", 100, &AssemblerNode::onTip, this, hints);
    if (params_.options.tension_source == TensionSource::kJointState) {
      tension_sub_ = nh.subscribe("kt/tendon_states", 100, &AssemblerNode::onJointState, this, hints);
    } else {
      tension_sub_ = nh.subscribe("kt/tendon_forces", 100, &AssemblerNode::onTendonForces, this, hints);
    }
    diagnostics_timer_ = nh.createTimer(ros::Duration(1.0), &AssemblerNode::onDiagnostics, this);
    const AssemblerOptions& o = params_.options;
    ROS_INFO(
        "limb_state_assembler: tip from %s (tip offset (%.4g, %.4g, %.4g) m in the marker's frame, at most %.4g m "
        "from the base), tensions from %s (%s, at most %.4g N); pairs within %.4g s, stale after %.4g s; states in %s "
        "on %s",
        tip_sub_.getTopic().c_str(), o.tip_offset.x(), o.tip_offset.y(), o.tip_offset.z(), o.max_tip_distance,
        tension_sub_.getTopic().c_str(), toString(o.tension_source), o.max_tension, o.max_interval, o.max_age,
        o.base_frame.c_str(), state_pub_.getTopic().c_str());
  }

 private:
  void onTip(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    const std::int64_t now = nowNs();
    MarkerPose marker;
    marker.stamp_ns = ns(msg->header.stamp);
    const geometry_msgs::Point& p = msg->pose.position;
    const geometry_msgs::Quaternion& q = msg->pose.orientation;
    marker.position = Eigen::Vector3d(p.x, p.y, p.z);
    marker.orientation = Eigen::Quaterniond(q.w, q.x, q.y, q.z);  // as sent: a bad quaternion reaches the check
    if (msg->header.frame_id != params_.options.base_frame) {
      Eigen::Isometry3d base_T_frame;
      if (!lookup(msg->header, base_T_frame)) return;
      marker.position = base_T_frame * marker.position;
      marker.orientation = Eigen::Quaterniond(base_T_frame.linear()) * marker.orientation;
    }
    TipSample tip;
    if (const auto problem = assembler_.checkMarker(marker, now, tip)) return warn(*problem);
    auto checked = boost::make_shared<geometry_msgs::PoseStamped>();
    checked->header.stamp = msg->header.stamp;
    checked->header.frame_id = params_.options.base_frame;
    checked->pose.position.x = tip.tip.x();
    checked->pose.position.y = tip.tip.y();
    checked->pose.position.z = tip.tip.z();
    checked->pose.orientation = tf2::toMsg(tip.orientation);
    pairing_.addTip(checked);
  }

  // The transform from the message's frame to base_frame at its stamp; a failure is recorded and warned about.
  bool lookup(const std_msgs::Header& header, Eigen::Isometry3d& base_T_frame) {
    if (header.frame_id.empty()) {
      warn(Problem{Severity::kError, "the tip pose has no frame_id"}, true);
      return false;
    }
    try {
      base_T_frame = tf2::transformToEigen(tf_buffer_.lookupTransform(params_.options.base_frame, header.frame_id,
                                                                      header.stamp, ros::Duration(params_.tf_timeout)));
      return true;
    } catch (const tf2::TransformException& e) {
      warn(Problem{Severity::kError, "no transform from the tip pose's frame '" + header.frame_id + "' to " +
                                         params_.options.base_frame + " at its stamp: " + e.what()},
           true);
      return false;
    }
  }

  void onJointState(const sensor_msgs::JointState::ConstPtr& msg) {
    TensionSample sample;
    sample.stamp_ns = ns(msg->header.stamp);
    if (const auto problem =
            tensionsFromJointState(msg->name, msg->effort, params_.options.tendon_names, sample.tension)) {
      return warn(*problem, true);
    }
    addTensions(sample, msg->header);
  }

  void onTendonForces(const kt_msgs::TendonForces::ConstPtr& msg) {
    TensionSample sample;
    sample.stamp_ns = ns(msg->header.stamp);
    for (int i = 0; i < 4; ++i) sample.tension(i) = msg->tension[i];
    addTensions(sample, msg->header);
  }

  void addTensions(const TensionSample& sample, const std_msgs::Header& header) {
    if (const auto problem = assembler_.checkTensions(sample, nowNs())) return warn(*problem);
    auto checked = boost::make_shared<kt_msgs::TendonForces>();
    checked->header.stamp = header.stamp;
    for (int i = 0; i < 4; ++i) checked->tension[i] = sample.tension(i);
    pairing_.addTensions(checked);
  }

  void onPair(const geometry_msgs::PoseStamped& tip_msg, const kt_msgs::TendonForces& tension_msg) {
    TipSample tip;
    tip.tip = Eigen::Vector3d(tip_msg.pose.position.x, tip_msg.pose.position.y, tip_msg.pose.position.z);
    tf2::fromMsg(tip_msg.pose.orientation, tip.orientation);
    tip.stamp_ns = ns(tip_msg.header.stamp);
    TensionSample tensions;
    for (int i = 0; i < 4; ++i) tensions.tension(i) = tension_msg.tension[i];
    tensions.stamp_ns = ns(tension_msg.header.stamp);
    AssembledState state;
    if (const auto problem = assembler_.assemble(tip, tensions, nowNs(), state)) return warn(*problem);
    kt_msgs::LimbState msg;
    msg.header.stamp.fromNSec(static_cast<std::uint64_t>(state.stamp_ns));
    msg.header.frame_id = params_.options.base_frame;
    for (int i = 0; i < 4; ++i) msg.tension[i] = state.tension(i);
    msg.tip_pose = tip_msg.pose;
    msg.converged = true;  // a measurement: no solve behind it
    state_pub_.publish(msg);
  }

  // A throttled warning per problem; `record` for the ones the core has not counted (found here, not by a check).
  void warn(const Problem& problem, bool record = false) {
    if (record) assembler_.record(problem);
    if (problem.severity == Severity::kError) {
      ROS_WARN_THROTTLE(1.0, "limb_state_assembler: rejected a malformed message: %s", problem.reason.c_str());
    } else {
      ROS_WARN_THROTTLE(1.0, "limb_state_assembler: not used: %s", problem.reason.c_str());
    }
  }

  void onDiagnostics(const ros::TimerEvent&) {
    const Health h = assembler_.report(nowNs());
    if (h.level != Severity::kOk) {
      ROS_WARN_THROTTLE(5.0, "limb_state_assembler: %s", h.message.c_str());
    }
    diagnostic_msgs::DiagnosticStatus status;
    status.name = ros::this_node::getName() + kDiagnosticName;
    status.hardware_id = params_.options.base_frame;
    status.level = h.level == Severity::kError  ? diagnostic_msgs::DiagnosticStatus::ERROR
                   : h.level == Severity::kWarn ? diagnostic_msgs::DiagnosticStatus::WARN
                                                : diagnostic_msgs::DiagnosticStatus::OK;
    status.message = h.message;
    auto keyValue = [](const std::string& key, const std::string& value) {
      diagnostic_msgs::KeyValue kv;
      kv.key = key;
      kv.value = value;
      return kv;
    };
    status.values = {keyValue("published_states", std::to_string(h.published)),
                     keyValue("malformed_messages", std::to_string(h.malformed)),
                     keyValue("timing_rejections", std::to_string(h.timing)),
                     keyValue("tip_topic", tip_sub_.getTopic()), keyValue("tension_topic", tension_sub_.getTopic())};
    diagnostic_msgs::DiagnosticArray array;
    array.header.stamp = ros::Time::now();
    array.status.push_back(status);
    diagnostics_pub_.publish(array);
  }

  AssemblerParameters params_;
  LimbStateAssembler assembler_;
  TipTensionPairing pairing_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Publisher state_pub_, diagnostics_pub_;
  ros::Subscriber tip_sub_, tension_sub_;
  ros::Timer diagnostics_timer_;
};

}  // namespace
}  // namespace sensors
}  // namespace kt_bringup

int main(int argc, char** argv) {
  ros::init(argc, argv, "limb_state_assembler");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    const kt_bringup::sensors::AssemblerParameters params = kt_bringup::sensors::loadFromROS(private_nh);
    kt_bringup::sensors::AssemblerNode node(nh, params);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("limb_state_assembler: %s", e.what());
    return 1;
  }
  return 0;
}
