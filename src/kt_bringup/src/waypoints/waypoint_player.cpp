// waypoint_player: publishes a goal trajectory for the tip on kt/goal (geometry_msgs/PointStamped), one point per
// 1 / rate seconds, stamped when sent. It waits for a subscriber first (goals sent to nobody would be lost) and exits
// after `loops` passes (0: forever).
//
// Parameters (private; SI units, see waypoints/trajectory.hpp):
//   ~shape            circle | figure_eight | random | file                         (default circle)
//   ~rate             goals per second, > 0                                          (default 2)
//   ~frame            frame_id of the goals                                          (default limb_base)
//   ~centre           [x, y, z] m of the circle / figure-eight                       (default [0.55, 0, 0])
//   ~radius           m                                                              (default 0.12)
//   ~plane            yz | xz | xy                                                   (default yz)
//   ~on_shell         lift each circle / figure-eight point onto the limb's reachable shell (keep y, z; move x),
//                     for goals in limb_base                                          (default true)
//   ~count            points per pass for circle, figure_eight, random, >= 1         (default 24)
//   ~file             waypoint file for shape file ("x y z" per line)
//   ~seed             random: seed of the tensions                                   (default 1)
//   ~loops            passes over the trajectory, 0 = forever                        (default 0)
//   ~startup_timeout  s to wait for a subscriber of kt/goal                          (default 30)
//   ~start_delay      s between the subscriber appearing and the first goal          (default 1)
//   ~markers          publish the whole trajectory once, latched, on kt/goal_markers
//                     (visualization_msgs/MarkerArray: a SPHERE_LIST in ~frame)      (default true)
#include "waypoints/trajectory.hpp"

#include <geometry_msgs/PointStamped.h>
#include <ros/ros.h>
#include <visualization_msgs/MarkerArray.h>

#include "kt_cosserat_sim/ros_markers.hpp"

#include <string>
#include <vector>

namespace {

using kt_bringup::Point;
using kt_bringup::TrajectoryError;

struct Params {
  std::string shape = "circle";
  double rate = 2.0;
  std::string frame = "limb_base";
  Point centre{0.55, 0.0, 0.0};
  double radius = 0.12;
  std::string plane = "yz";
  bool on_shell = true;
  int count = 24;
  std::string file;
  int seed = 1;
  int loops = 0;
  double startup_timeout = 30.0;
  double start_delay = 1.0;
  bool markers = true;
};

// Leaves `value` as it is when the parameter is not set; a parameter of the wrong type is an error, not a default.
template <typename T>
void optional(const ros::NodeHandle& pnh, const std::string& key, T& value) {
  if (pnh.hasParam(key) && !pnh.getParam(key, value)) {
    throw TrajectoryError("parameter " + pnh.resolveName(key) + " has the wrong type");
  }
}

// [x, y, z] of numbers; YAML writes 0 as an integer, which roscpp's getParam(std::vector<double>) refuses.
Point toPoint(XmlRpc::XmlRpcValue& value, const std::string& name) {
  const auto number = [](XmlRpc::XmlRpcValue& v) {
    return v.getType() == XmlRpc::XmlRpcValue::TypeInt || v.getType() == XmlRpc::XmlRpcValue::TypeDouble;
  };
  if (value.getType() != XmlRpc::XmlRpcValue::TypeArray || value.size() != 3 || !number(value[0]) ||
      !number(value[1]) || !number(value[2])) {
    throw TrajectoryError(name + " must be [x, y, z] in metres");
  }
  Point p;
  for (int i = 0; i < 3; ++i) {
    p[i] =
        value[i].getType() == XmlRpc::XmlRpcValue::TypeInt ? static_cast<int>(value[i]) : static_cast<double>(value[i]);
  }
  return p;
}

Params loadParams(const ros::NodeHandle& pnh) {
  Params p;
  optional(pnh, "shape", p.shape);
  optional(pnh, "rate", p.rate);
  optional(pnh, "frame", p.frame);
  XmlRpc::XmlRpcValue centre;
  if (pnh.getParam("centre", centre)) p.centre = toPoint(centre, pnh.resolveName("centre"));
  optional(pnh, "radius", p.radius);
  optional(pnh, "plane", p.plane);
  optional(pnh, "on_shell", p.on_shell);
  optional(pnh, "count", p.count);
  optional(pnh, "file", p.file);
  optional(pnh, "seed", p.seed);
  optional(pnh, "loops", p.loops);
  optional(pnh, "startup_timeout", p.startup_timeout);
  optional(pnh, "start_delay", p.start_delay);
  optional(pnh, "markers", p.markers);
  if (!(p.rate > 0.0)) throw TrajectoryError(pnh.resolveName("rate") + " must be positive (Hz)");
  if (p.frame.empty()) throw TrajectoryError(pnh.resolveName("frame") + " must not be empty");
  if (p.loops < 0) throw TrajectoryError(pnh.resolveName("loops") + " must be >= 0 (0 = forever)");
  if (p.seed < 0) throw TrajectoryError(pnh.resolveName("seed") + " must be >= 0");
  if (!(p.startup_timeout >= 0.0) || !(p.start_delay >= 0.0)) {
    throw TrajectoryError(pnh.resolveName("startup_timeout") + " and " + pnh.resolveName("start_delay") +
                          " must be >= 0 s");
  }
  return p;
}

std::vector<Point> makeTrajectory(const Params& p) {
  // The library's default limb: config/limb.yaml, which limb_sim_node runs, holds exactly these values.
  const kt_cosserat_sim::LimbModel model;
  if (p.shape == "file") {
    if (p.file.empty()) throw TrajectoryError("shape file needs the parameter ~file");
    return kt_bringup::loadWaypointFile(p.file);
  }
  if (p.shape == "random") return kt_bringup::randomReachablePoints(p.count, static_cast<std::uint32_t>(p.seed), model);
  std::vector<Point> points;
  if (p.shape == "circle") {
    points = kt_bringup::circle(p.centre, p.radius, kt_bringup::parsePlane(p.plane), p.count);
  } else if (p.shape == "figure_eight") {
    points = kt_bringup::figureEight(p.centre, p.radius, kt_bringup::parsePlane(p.plane), p.count);
  } else {
    throw TrajectoryError("unknown shape '" + p.shape + "' (expected circle, figure_eight, random or file)");
  }
  if (p.on_shell) {
    const kt_bringup::ShellProfile shell(model);
    for (Point& point : points) point = shell.lift(point);
  }
  return points;
}

// Every goal of the trajectory as one marker, so that rviz and marker_snapshot_node show the tip trail over them.
visualization_msgs::MarkerArray goalMarkers(const std::vector<Point>& points, const std::string& frame) {
  namespace markers = kt_cosserat_sim::ros_markers;
  std_msgs::Header header;
  header.frame_id = frame;
  visualization_msgs::Marker m = markers::baseMarker(header, "waypoints", 0, visualization_msgs::Marker::SPHERE_LIST);
  m.scale.x = m.scale.y = m.scale.z = 0.008;  // m: smaller than kt_inverse_node's 15 mm sphere of the current goal
  m.color = markers::rgba(0.85f, 0.15f, 0.85f, 1.0f);
  for (const Point& p : points) m.points.push_back(markers::toPoint(p));
  visualization_msgs::MarkerArray array;
  array.markers.push_back(m);
  return array;
}

int run(ros::NodeHandle& nh, ros::NodeHandle& pnh) {
  const Params params = loadParams(pnh);
  const std::vector<Point> points = makeTrajectory(params);
  ROS_INFO("waypoint_player: %s of %zu points at %g Hz in %s, %s", params.shape.c_str(), points.size(), params.rate,
           params.frame.c_str(), params.loops == 0 ? "forever" : (std::to_string(params.loops) + " pass(es)").c_str());

  ros::Publisher pub = nh.advertise<geometry_msgs::PointStamped>("kt/goal", 100);
  ros::Publisher marker_pub;
  if (params.markers) {
    marker_pub = nh.advertise<visualization_msgs::MarkerArray>("kt/goal_markers", 1, true);
    marker_pub.publish(goalMarkers(points, params.frame));
  }
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(params.startup_timeout);
  while (ros::ok() && pub.getNumSubscribers() == 0) {
    if (ros::WallTime::now() > end) {
      ROS_ERROR("waypoint_player: nobody subscribed to %s within %.0f s; is kt_inverse_node running?",
                pub.getTopic().c_str(), params.startup_timeout);
      return 1;
    }
    ros::WallDuration(0.05).sleep();
  }
  ros::WallDuration(params.start_delay).sleep();

  ros::Rate rate(params.rate);
  std::size_t sent = 0;
  for (int loop = 0; ros::ok() && (params.loops == 0 || loop < params.loops); ++loop) {
    for (const Point& p : points) {
      if (!ros::ok()) break;
      geometry_msgs::PointStamped goal;
      goal.header.stamp = ros::Time::now();
      goal.header.frame_id = params.frame;
      goal.point.x = p.x();
      goal.point.y = p.y();
      goal.point.z = p.z();
      pub.publish(goal);
      ++sent;
      rate.sleep();
    }
  }
  ROS_INFO("waypoint_player: sent %zu goals", sent);
  return ros::ok() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "waypoint_player");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    return run(nh, pnh);
  } catch (const std::exception& e) {
    ROS_FATAL("waypoint_player: %s", e.what());
    return 1;
  }
}
