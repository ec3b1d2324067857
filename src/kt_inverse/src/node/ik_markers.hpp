// rviz markers of kt_inverse_node on /kt/ik_markers: the current goal, the trail of measured tips and the nearest
// reachable tip of an unreachable goal. Message types
// only (no node handle), so they are tested without a master.
#pragma once

#include <std_msgs/Header.h>
#include <visualization_msgs/MarkerArray.h>
#include <Eigen/Core>

#include <deque>
#include <optional>

namespace kt_inverse {
namespace inverse_node {

constexpr const char* kGoalNamespace = "goal";        // SPHERE at the goal being executed (or the last one)
constexpr const char* kTrailNamespace = "tip_trail";  // LINE_STRIP through the last trail_length measured tips
constexpr const char* kNearestNamespace = "nearest_reachable";  // SPHERE at the nearest tip of an unreachable goal
constexpr double kGoalDiameter = 0.015;                         // m
constexpr double kTrailWidth = 0.002;                           // m

/// The goal sphere (when there is a goal), the trail (when it has two points or more) and the nearest reachable tip
/// of an unreachable goal (when given), in header.frame_id. Frame-locked, never expiring: they are republished
/// whenever they change.
visualization_msgs::MarkerArray makeIkMarkers(const std::optional<Eigen::Vector3d>& goal,
                                              const std::deque<Eigen::Vector3d>& trail, const std_msgs::Header& header,
                                              const std::optional<Eigen::Vector3d>& nearest = std::nullopt);
/// Removes the nearest-reachable sphere (the goal after an unreachable one is reachable).
visualization_msgs::Marker deleteNearestMarker(const std_msgs::Header& header);

}  // namespace inverse_node
}  // namespace kt_inverse
