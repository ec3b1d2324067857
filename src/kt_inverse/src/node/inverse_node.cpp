// kt_inverse_node: inverse kinematics of the limb with the Kinematics Transformer (or the FFNN baseline). A thin ROS
// adapter over the kt_inverse runtime: goals in (kt/goal, kt/goal_path), tendon commands out (kt/tendon_command),
// the measured limb state (kt/limb_state) fills the model's state token. The execution logic (steps, tolerance,
// queue) is waypoint_executor.cpp, the parameters inverse_node_parameters.cpp, the markers ik_markers.cpp.
//
// Goal policy:
// - A goal is rejected (logged, nothing published, counted) when it is not finite, when tf2 cannot transform its
//   frame to base_frame right now (the lookup waits at most tf_timeout, default 0: the callback never blocks), or
//   before the first limb state. A goal_path with one bad pose is rejected as a whole.
// - When idle, a goal runs the model at once in its callback, from the latest measured state: that is the latency
//   path. Otherwise it waits in a bounded queue of goal_queue_size waypoints in which the newest win: a goal into a
//   full queue drops the oldest queued one (counted as dropped). A stream of goals describes where the tip should be
//   now, so stale goals are the ones to lose; the bound keeps a flood from growing memory and delay.
// - Each command carries the stamp of its goal (the receive time for a goal stamped 0), so a command can be
//   matched to its goal (kt_inverse_latency does).
// - With steps_per_waypoint > 1, the next step runs when a limb state stamped later than the command arrives, until
//   the tip is within tolerance of the goal or the steps are used; then the next queued waypoint starts.
// - ~reset (std_srvs/Trigger) clears the model's history and the queue.
#include "ik_markers.hpp"
#include "inverse_node_parameters.hpp"
#include "waypoint_executor.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PointStamped.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <exception>
#include <optional>
#include <string>
#include <vector>

namespace kt_inverse {
namespace inverse_node {
namespace {

constexpr const char* kDiagnosticName = "kt_inverse_node: inverse kinematics";

bool isFinite(const geometry_msgs::Point& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

// Latency goal received -> command published, µs.
struct LatencyStats {
  double last = 0.0, sum = 0.0, max = 0.0;
  long count = 0;
  void add(double us) {
    last = us;
    sum += us;
    max = std::max(max, us);
    ++count;
  }
};

diagnostic_msgs::KeyValue keyValue(const std::string& key, const std::string& value) {
  diagnostic_msgs::KeyValue kv;
  kv.key = key;
  kv.value = value;
  return kv;
}

class InverseNode {
 public:
  InverseNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const InverseNodeParameters& params)
      : params_(params),
        executor_(loadPredictor(params.modelPath(), params.variant), params.executorOptions()),
        tf_listener_(tf_buffer_) {
    // Latched: a command is a set-point, and a limb that connects after it was published (at start-up, the first
    // goal can beat the limb's connection) must still receive it.
    command_pub_ = nh.advertise<kt_msgs::TendonForces>("kt/tendon_command", 10, true);
    marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("kt/ik_markers", 1, true);
    diagnostics_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
    // Deep subscriber queues: the callbacks are short, and a goal the transport dropped could not be counted.
    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    goal_sub_ = nh.subscribe("kt/goal", 100, &InverseNode::onGoal, this, hints);
    path_sub_ = nh.subscribe("kt/goal_path", 10, &InverseNode::onPath, this, hints);
    state_sub_ = nh.subscribe("kt/limb_state", 100, &InverseNode::onState, this, hints);
    reset_srv_ = private_nh.advertiseService("reset", &InverseNode::onReset, this);
    diagnostics_timer_ = nh.createTimer(ros::Duration(1.0), &InverseNode::onDiagnostics, this);
    marker_timer_ = nh.createTimer(ros::Duration(0.1), &InverseNode::onMarkerTimer, this);
    ROS_INFO(
        "kt_inverse_node: %s model %s; %d step(s) per waypoint, tolerance %.4g m, tensions in [0, %.4g] N, queue of "
        "%d goals; goals on %s and %s, commands on %s",
        variantName(params_.variant).c_str(), params_.modelPath().c_str(), params_.steps_per_waypoint,
        params_.tolerance, params_.max_tension, params_.goal_queue_size, goal_sub_.getTopic().c_str(),
        path_sub_.getTopic().c_str(), command_pub_.getTopic().c_str());
  }

 private:
  void onGoal(const geometry_msgs::PointStamped::ConstPtr& msg) {
    const auto received = std::chrono::steady_clock::now();
    const std::string& frame = msg->header.frame_id;
    if (!isFinite(msg->point)) {
      return reject("goal (" + std::to_string(msg->point.x) + ", " + std::to_string(msg->point.y) + ", " +
                        std::to_string(msg->point.z) + ") is not finite",
                    frame);
    }
    std::string problem;
    const std::optional<geometry_msgs::TransformStamped> transform = lookup(msg->header, problem);
    if (!transform) return reject(problem, frame);
    geometry_msgs::Point target;
    tf2::doTransform(msg->point, target, *transform);
    submit({makeWaypoint(target, msg->header.stamp, received)}, frame);
  }

  void onPath(const nav_msgs::Path::ConstPtr& msg) {
    const auto received = std::chrono::steady_clock::now();
    const std::string& frame = msg->header.frame_id;
    if (msg->poses.empty()) return reject("the goal_path has no poses", frame);
    std::string problem;
    const std::optional<geometry_msgs::TransformStamped> transform = lookup(msg->header, problem);
    if (!transform) return reject("goal_path: " + problem, frame);
    std::vector<Waypoint> waypoints;
    waypoints.reserve(msg->poses.size());
    for (std::size_t i = 0; i < msg->poses.size(); ++i) {
      const geometry_msgs::PoseStamped& pose = msg->poses[i];
      if (!isFinite(pose.pose.position)) {
        return reject("goal_path pose " + std::to_string(i) + " is not finite; the whole path is rejected", frame);
      }
      geometry_msgs::Point target;
      tf2::doTransform(pose.pose.position, target, *transform);
      // A pose's own stamp identifies its commands; poses stamped 0 take the path's stamp.
      const ros::Time stamp = pose.header.stamp.isZero() ? msg->header.stamp : pose.header.stamp;
      waypoints.push_back(makeWaypoint(target, stamp, received));
    }
    submit(waypoints, frame);
  }

  void onState(const kt_msgs::LimbState::ConstPtr& msg) {
    const geometry_msgs::Point& p = msg->tip_pose.position;
    Measurement m;
    m.tip = Eigen::Vector3d(p.x, p.y, p.z);
    m.tension = Eigen::Vector4d(msg->tension[0], msg->tension[1], msg->tension[2], msg->tension[3]);
    if (!m.tip.allFinite() || !m.tension.allFinite()) {
      ROS_WARN_THROTTLE(1.0, "kt_inverse_node: ignoring a limb state with a non-finite tip or tension");
      return;
    }
    if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.base_frame) {
      ROS_WARN_THROTTLE(1.0, "kt_inverse_node: ignoring a limb state in frame '%s': it must be in '%s'",
                        msg->header.frame_id.c_str(), params_.base_frame.c_str());
      return;
    }
    // A state stamped 0 (a limb without a clock) counts as measured when it arrives.
    m.stamp_ns =
        static_cast<std::int64_t>((msg->header.stamp.isZero() ? ros::Time::now() : msg->header.stamp).toNSec());
    trail_.push_back(m.tip);
    if (trail_.size() > static_cast<std::size_t>(params_.trail_length)) trail_.pop_front();
    markers_changed_ = true;
    handle(executor_.onMeasurement(m, nowNs()));
  }

  bool onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    const std::size_t queued = executor_.queued();
    executor_.reset();
    res.success = true;
    res.message = "cleared the model history and " + std::to_string(queued) + " queued goal(s)";
    ROS_INFO("kt_inverse_node: reset: %s", res.message.c_str());
    return true;
  }

  // The transform from the goal's frame to base_frame at the goal's stamp (latest for stamp 0), waiting at most
  // tf_timeout; base_frame itself needs no lookup.
  std::optional<geometry_msgs::TransformStamped> lookup(const std_msgs::Header& header, std::string& problem) {
    if (header.frame_id.empty()) {
      problem = "the goal has no frame_id (use " + params_.base_frame + ")";
      return std::nullopt;
    }
    if (header.frame_id == params_.base_frame) {
      geometry_msgs::TransformStamped identity;
      identity.transform.rotation.w = 1.0;
      return identity;
    }
    try {
      return tf_buffer_.lookupTransform(params_.base_frame, header.frame_id, header.stamp,
                                        ros::Duration(params_.tf_timeout));
    } catch (const tf2::TransformException& e) {
      problem = "no transform to " + params_.base_frame + ": " + e.what();
      return std::nullopt;
    }
  }

  Waypoint makeWaypoint(const geometry_msgs::Point& target, const ros::Time& stamp,
                        std::chrono::steady_clock::time_point received) const {
    Waypoint w;
    w.target = Eigen::Vector3d(target.x, target.y, target.z);
    w.stamp_ns = static_cast<std::int64_t>((stamp.isZero() ? ros::Time::now() : stamp).toNSec());
    w.received = received;
    return w;
  }

  void submit(const std::vector<Waypoint>& waypoints, const std::string& frame) {
    const std::optional<WaypointExecutor::Result> result = executor_.addWaypoints(waypoints, nowNs());
    if (!result) return reject("no limb state has arrived yet on kt/limb_state", frame);
    handle(*result);
  }

  void handle(const WaypointExecutor::Result& result) {
    if (result.dropped > 0) {
      dropped_ += result.dropped;
      ROS_WARN_THROTTLE(1.0, "kt_inverse_node: goal queue full (%d): dropped the oldest goal(s), %lu so far",
                        params_.goal_queue_size, dropped_);
    }
    if (result.error) {
      ROS_ERROR_THROTTLE(1.0, "kt_inverse_node: the model step failed (%s); the waypoint is abandoned",
                         result.error->c_str());
    }
    if (result.finished_error) tracking_error_ = result.finished_error;
    if (result.command) publish(*result.command);
  }

  void publish(const Command& command) {
    kt_msgs::TendonForces msg;
    msg.header.stamp.fromNSec(static_cast<uint64_t>(command.waypoint.stamp_ns));
    msg.header.frame_id = params_.base_frame;
    for (int i = 0; i < 4; ++i) msg.tension[i] = command.tension(i);
    command_pub_.publish(msg);
    if (command.step == 1) {
      const auto elapsed = std::chrono::steady_clock::now() - command.waypoint.received;
      latency_.add(std::chrono::duration<double, std::micro>(elapsed).count());
    }
    goal_ = command.waypoint.target;
    markers_changed_ = true;
  }

  void reject(const std::string& problem, const std::string& frame) {
    ++rejected_;
    ROS_WARN_THROTTLE(1.0, "kt_inverse_node: rejected goal in frame '%s': %s (%lu rejected so far)", frame.c_str(),
                      problem.c_str(), rejected_);
  }

  void onDiagnostics(const ros::TimerEvent&) {
    diagnostic_msgs::DiagnosticStatus status;
    status.name = kDiagnosticName;
    status.hardware_id = params_.base_frame;
    if (executor_.hasMeasurement()) {
      status.level = diagnostic_msgs::DiagnosticStatus::OK;
      status.message = executor_.busy() ? "executing" : "idle";
    } else {
      status.level = diagnostic_msgs::DiagnosticStatus::WARN;
      status.message = "no limb state received yet on kt/limb_state";
    }
    auto number = [](double v) { return std::to_string(v); };
    status.values = {
        keyValue("model_file", params_.modelPath()),
        keyValue("variant", variantName(params_.variant)),
        keyValue("steps_per_waypoint", std::to_string(params_.steps_per_waypoint)),
        keyValue("latency_last_us", number(latency_.last)),
        keyValue("latency_mean_us", number(latency_.count > 0 ? latency_.sum / latency_.count : 0.0)),
        keyValue("latency_max_us", number(latency_.max)),
        keyValue("commanded_waypoints", std::to_string(latency_.count)),
        keyValue("tracking_error_m", tracking_error_ ? number(*tracking_error_) : "none yet"),
        keyValue("rejected_goals", std::to_string(rejected_)),
        keyValue("dropped_goals", std::to_string(dropped_)),
        keyValue("queued_goals", std::to_string(executor_.queued())),
    };
    diagnostic_msgs::DiagnosticArray array;
    array.header.stamp = ros::Time::now();
    array.status.push_back(status);
    diagnostics_pub_.publish(array);
  }

  // Markers at most at 10 Hz: a flood of states or goals must not flood rviz.
  void onMarkerTimer(const ros::TimerEvent&) {
    if (!markers_changed_) return;
    markers_changed_ = false;
    std_msgs::Header header;  // stamp 0: rviz draws with the latest transform
    header.frame_id = params_.base_frame;
    marker_pub_.publish(makeIkMarkers(goal_, trail_, header));
  }

  static std::int64_t nowNs() { return static_cast<std::int64_t>(ros::Time::now().toNSec()); }

  InverseNodeParameters params_;
  WaypointExecutor executor_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Publisher command_pub_, marker_pub_, diagnostics_pub_;
  ros::Subscriber goal_sub_, path_sub_, state_sub_;
  ros::ServiceServer reset_srv_;
  ros::Timer diagnostics_timer_, marker_timer_;

  LatencyStats latency_;
  std::optional<double> tracking_error_;
  unsigned long rejected_ = 0, dropped_ = 0;
  std::optional<Eigen::Vector3d> goal_;
  std::deque<Eigen::Vector3d> trail_;
  bool markers_changed_ = false;
};

}  // namespace
}  // namespace inverse_node
}  // namespace kt_inverse

int main(int argc, char** argv) {
  ros::init(argc, argv, "kt_inverse_node");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    const kt_inverse::inverse_node::InverseNodeParameters params = kt_inverse::inverse_node::loadFromROS(private_nh);
    kt_inverse::inverse_node::InverseNode node(nh, private_nh, params);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("kt_inverse_node: %s", e.what());
    return 1;
  }
  return 0;
}
