// Library results to ROS messages. Message types only: no node, no master, unit-testable.
#pragma once

#include "kt_cosserat_sim/rod_solution.hpp"

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <std_msgs/Header.h>
#include <Eigen/Geometry>

#include <string>

namespace kt_cosserat_sim {
namespace limb_sim {

// The frame attached to a section in messages: x along the rod axis d3, y along d1, z along d2; it is the base frame
// itself at rest. R holds the section frame (d1 d2 d3) in limb_base, as in RodSolution.
Eigen::Matrix3d messageFrame(const Eigen::Matrix3d& R);

geometry_msgs::Pose toPose(const Eigen::Isometry3d& T);
Eigen::Isometry3d toIsometry(const geometry_msgs::Pose& pose);

// Pose of the tip (p(L) and messageFrame(R(L))) of a solved shape.
Eigen::Isometry3d tipTransform(const RodSolution& shape);

Tensions toTensions(const kt_msgs::TendonForces& msg);

// The state message: the shape (backbone, tip) from `shape`, the last good solution; tensions, converged,
// iterations, residual and message from `attempt`, the solve of the last accepted command (the same object when it
// converged).
kt_msgs::LimbState toLimbState(const RodSolution& shape, const RodSolution& attempt, const std_msgs::Header& header);

geometry_msgs::PoseStamped toTipPose(const kt_msgs::LimbState& state);

geometry_msgs::TransformStamped toTransform(const Eigen::Isometry3d& parent_T_child, const std_msgs::Header& header,
                                            const std::string& child_frame);

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
