// Closed-form SO(3)/SE(3) maps used to integrate the backbone kinematics exactly for piecewise-constant strains.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace kt_cosserat_sim {

// The hat map: skew(a) b = a x b.
Eigen::Matrix3d skew(const Eigen::Vector3d& a);

struct RigidTransform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  RigidTransform operator*(const RigidTransform& other) const { return {R * other.R, R * other.p + p}; }
};

// exp of the twist (v, w) of se(3): the rigid motion after unit "time" with body velocity v and angular rate w.
RigidTransform expTwist(const Eigen::Vector3d& v, const Eigen::Vector3d& w);

}  // namespace kt_cosserat_sim
