// marker_snapshot_node: keeps the markers of kt/markers and kt/ik_markers as rviz would and draws them off-screen
// (OSMesa, no X server) into a PNG: every ~period seconds when new markers came, on ~snapshot, and at shutdown.
// Parameters and their defaults: README, "Off-screen marker rendering".
#include "marker_conversion.hpp"
#include "offscreen_renderer.hpp"

#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <visualization_msgs/MarkerArray.h>

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_bringup::render {
namespace {

Eigen::Vector3d vectorParam(const ros::NodeHandle& pnh, const std::string& name, const Eigen::Vector3d& fallback) {
  std::vector<double> v;
  if (!pnh.getParam(name, v)) return fallback;
  if (v.size() != 3) throw std::invalid_argument("~" + name + " must be a list of 3 numbers");
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Camera cameraParams(const ros::NodeHandle& pnh) {
  Camera c;
  c.eye = vectorParam(pnh, "camera/eye", c.eye);
  c.target = vectorParam(pnh, "camera/target", c.target);
  c.up = vectorParam(pnh, "camera/up", c.up);
  pnh.param("camera/fov_deg", c.fov_deg, c.fov_deg);
  pnh.param("width", c.width, c.width);
  pnh.param("height", c.height, c.height);
  validate(c);
  return c;
}

class SnapshotNode {
 public:
  SnapshotNode(ros::NodeHandle& nh, ros::NodeHandle& pnh)
      : camera_(cameraParams(pnh)),
        output_(std::filesystem::absolute(pnh.param<std::string>("output", "snapshot.png")).string()),
        store_(pnh.param<std::string>("frame", "limb_base"), namespaceAlpha(pnh)),
        renderer_(renderOptions(pnh)) {
    const double period = pnh.param("period", 0.0);
    if (!(period >= 0.0)) throw std::invalid_argument("~period must be >= 0");
    for (const char* topic : {"kt/markers", "kt/ik_markers", "kt/goal_markers"}) {
      subscribers_.push_back(nh.subscribe(topic, 10, &SnapshotNode::onMarkers, this));
    }
    service_ = pnh.advertiseService("snapshot", &SnapshotNode::onSnapshot, this);
    // Wall time: snapshots keep coming while a bag replays with simulated time paused.
    if (period > 0.0) timer_ = nh.createWallTimer(ros::WallDuration(period), &SnapshotNode::onTimer, this);
    const std::string when = period > 0.0 ? "every " + std::to_string(period) + " s with new markers" : "on ~snapshot";
    ROS_INFO("marker_snapshot_node: %dx%d, frame %s, writing %s %s and at shutdown", camera_.width, camera_.height,
             store_.frame().c_str(), output_.c_str(), when.c_str());
  }

  // At shutdown: the last picture, if markers ever came.
  void finish() {
    std::string message;
    if (received_) write(message);
  }

 private:
  static std::map<std::string, double> namespaceAlpha(const ros::NodeHandle& pnh) {
    // The tendons run inside the tube: a translucent tube shows them.
    std::map<std::string, double> alpha{{"limb_tube", 0.45}};
    pnh.getParam("namespace_alpha", alpha);
    return alpha;
  }
  static RenderOptions renderOptions(const ros::NodeHandle& pnh) {
    RenderOptions o;
    pnh.param("supersample", o.supersample, o.supersample);
    return o;
  }

  void onMarkers(const visualization_msgs::MarkerArray::ConstPtr& msg) {
    const std::size_t skipped = store_.counts().total();
    store_.apply(*msg);
    received_ = fresh_ = true;
    if (store_.counts().total() > skipped) {
      const ConversionCounts& c = store_.counts();
      ROS_WARN_THROTTLE(10.0,
                        "marker_snapshot_node: markers skipped so far: %zu not in frame %s (no tf here), %zu of an "
                        "unsupported type or action, %zu invalid (NaN, zero scale, bad point count)",
                        c.wrong_frame, store_.frame().c_str(), c.unsupported, c.invalid);
    }
  }

  void onTimer(const ros::WallTimerEvent&) {
    std::string message;
    if (fresh_) write(message);
  }

  bool onSnapshot(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    res.success = write(res.message);
    return true;
  }

  // Renders and writes output_ (through a temporary file, so readers never see half a PNG); `message` gets the
  // path or the error.
  bool write(std::string& message) {
    try {
      const std::filesystem::path parent = std::filesystem::path(output_).parent_path();
      if (!parent.empty()) std::filesystem::create_directories(parent);
      kt_common::writePng(renderer_.render(store_.scene(), camera_), output_);
      fresh_ = false;
      message = output_;
      ROS_DEBUG("marker_snapshot_node: wrote %s (%zu markers)", output_.c_str(), store_.size());
      return true;
    } catch (const std::exception& e) {
      message = e.what();
      ROS_ERROR("marker_snapshot_node: no snapshot: %s", e.what());
      return false;
    }
  }

  Camera camera_;
  std::string output_;
  MarkerStore store_;
  OffscreenRenderer renderer_;
  std::vector<ros::Subscriber> subscribers_;
  ros::ServiceServer service_;
  ros::WallTimer timer_;
  bool received_ = false, fresh_ = false;
};

}  // namespace
}  // namespace kt_bringup::render

int main(int argc, char** argv) {
  ros::init(argc, argv, "marker_snapshot_node");
  ros::NodeHandle nh, pnh("~");
  try {
    kt_bringup::render::SnapshotNode node(nh, pnh);
    ros::spin();
    node.finish();
  } catch (const std::exception& e) {
    ROS_FATAL("marker_snapshot_node: %s", e.what());
    return 1;
  }
  return 0;
}
