#include "ik_markers.hpp"

#include "kt_cosserat_sim/ros_markers.hpp"

namespace kt_inverse {
namespace inverse_node {
using kt_cosserat_sim::ros_markers::baseMarker;
using kt_cosserat_sim::ros_markers::rgba;
using kt_cosserat_sim::ros_markers::toPoint;

visualization_msgs::MarkerArray makeIkMarkers(const std::optional<Eigen::Vector3d>& goal,
                                              const std::deque<Eigen::Vector3d>& trail, const std_msgs::Header& header,
                                              const std::optional<Eigen::Vector3d>& nearest) {
  visualization_msgs::MarkerArray array;
  if (goal) {
    visualization_msgs::Marker m = baseMarker(header, kGoalNamespace, 0, visualization_msgs::Marker::SPHERE);
    m.pose.position = toPoint(*goal);
    m.scale.x = m.scale.y = m.scale.z = kGoalDiameter;
    m.color = rgba(0.1f, 0.4f, 1.0f, 0.8f);
    array.markers.push_back(m);
  }
  if (trail.size() >= 2) {
    visualization_msgs::Marker m = baseMarker(header, kTrailNamespace, 0, visualization_msgs::Marker::LINE_STRIP);
    m.scale.x = kTrailWidth;
    m.color = rgba(1.0f, 0.8f, 0.1f, 1.0f);
    m.points.reserve(trail.size());
    for (const Eigen::Vector3d& p : trail) m.points.push_back(toPoint(p));
    array.markers.push_back(m);
  }
  if (nearest) {
    visualization_msgs::Marker m = baseMarker(header, kNearestNamespace, 0, visualization_msgs::Marker::SPHERE);
    m.pose.position = toPoint(*nearest);
    m.scale.x = m.scale.y = m.scale.z = kGoalDiameter;
    m.color = rgba(1.0f, 0.3f, 0.1f, 0.9f);
    array.markers.push_back(m);
  }
  return array;
}

visualization_msgs::Marker deleteNearestMarker(const std_msgs::Header& header) {
  visualization_msgs::Marker m = baseMarker(header, kNearestNamespace, 0, visualization_msgs::Marker::SPHERE);
  m.action = visualization_msgs::Marker::DELETE;
  return m;
}

}  // namespace inverse_node
}  // namespace kt_inverse
