// Orientation of the section frame at the base in limb_base: the rod axis d3 along +x, d1 along +y and d2 along +z,
// so that tendon 1 (angle 0) lies on +y, tendon 2 on +z, tendon 3 on -y and tendon 4 on -z.
#pragma once

#include <Eigen/Core>

namespace kt_cosserat_sim {

inline Eigen::Matrix3d baseOrientation() {
  Eigen::Matrix3d R0;
  R0.col(0) = Eigen::Vector3d::UnitY();
  R0.col(1) = Eigen::Vector3d::UnitZ();
  R0.col(2) = Eigen::Vector3d::UnitX();
  return R0;
}

}  // namespace kt_cosserat_sim
