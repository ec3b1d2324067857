#include "ik_markers.hpp"

namespace kt_inverse {
namespace inverse_node {
namespace {

geometry_msgs::Point toPoint(const Eigen::Vector3d& p) {
  geometry_msgs::Point out;
  out.x = p.x();
  out.y = p.y();
  out.z = p.z();
  return out;
}

visualization_msgs::Marker baseMarker(const std_msgs::Header& header, const char* ns, int type) {
  visualization_msgs::Marker m;
  m.header = header;
  m.ns = ns;
  m.id = 0;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.frame_locked = true;
  return m;
}

}  // namespace

visualization_msgs::MarkerArray makeIkMarkers(const std::optional<Eigen::Vector3d>& goal,
                                              const std::deque<Eigen::Vector3d>& trail,
                                              const std_msgs::Header& header) {
  visualization_msgs::MarkerArray array;
  if (goal) {
    visualization_msgs::Marker m = baseMarker(header, kGoalNamespace, visualization_msgs::Marker::SPHERE);
    m.pose.position = toPoint(*goal);
    m.scale.x = m.scale.y = m.scale.z = kGoalDiameter;
    m.color.r = 0.1f;
    m.color.g = 0.4f;
    m.color.b = 1.0f;
    m.color.a = 0.8f;
    array.markers.push_back(m);
  }
  if (trail.size() >= 2) {
    visualization_msgs::Marker m = baseMarker(header, kTrailNamespace, visualization_msgs::Marker::LINE_STRIP);
    m.scale.x = kTrailWidth;
    m.color.r = 1.0f;
    m.color.g = 0.8f;
    m.color.b = 0.1f;
    m.color.a = 1.0f;
    m.points.reserve(trail.size());
    for (const Eigen::Vector3d& p : trail) m.points.push_back(toPoint(p));
    array.markers.push_back(m);
  }
  return array;
}

}  // namespace inverse_node
}  // namespace kt_inverse
