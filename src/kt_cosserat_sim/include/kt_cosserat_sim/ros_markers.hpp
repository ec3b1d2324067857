// Building blocks of the rviz markers the nodes publish (limb_sim_node's rod, kt_inverse_node's goal and tip trail).
// For the ROS nodes only, like ros_parameter_reader.hpp: the ROS-free kt_cosserat_model does not include it.
// Message types only (no node handle), so marker code built on it is tested without a master.
#pragma once

#include <geometry_msgs/Point.h>
#include <ros/duration.h>
#include <std_msgs/ColorRGBA.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/Marker.h>
#include <Eigen/Core>

namespace kt_cosserat_sim {
namespace ros_markers {

inline geometry_msgs::Point toPoint(const Eigen::Vector3d& v) {
  geometry_msgs::Point p;
  p.x = v.x();
  p.y = v.y();
  p.z = v.z();
  return p;
}

inline std_msgs::ColorRGBA rgba(float r, float g, float b, float a) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

/// An ADD marker of `type` at the header's frame origin, unit scale, identity pose, never expiring, locked to its
/// frame (rviz redraws it when tf moves the frame).
inline visualization_msgs::Marker baseMarker(const std_msgs::Header& header, const char* ns, int id, int type) {
  visualization_msgs::Marker m;
  m.header = header;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
  m.frame_locked = true;
  m.lifetime = ros::Duration(0.0);
  return m;
}

}  // namespace ros_markers
}  // namespace kt_cosserat_sim
