// Triangle meshes of the solid rviz shapes (box, cylinder, cone, arrow) for the Scene. ROS-free.
#pragma once

#include "marker_scene.hpp"

#include <Eigen/Geometry>

namespace kt_bringup::render {

// The unit cube [-0.5, 0.5]^3 mapped by `transform`.
void appendBox(Scene& scene, const Eigen::Affine3d& transform, const Rgba& colour);
// A closed frustum along z from -0.5 (radius r0) to +0.5 (radius r1), mapped by `transform`: a cylinder of diameter 1
// for r0 = r1 = 0.5, a cone for r1 = 0.
void appendFrustum(Scene& scene, const Eigen::Affine3d& transform, double r0, double r1, const Rgba& colour,
                   int sides = 24);
// An arrow from `from` to `to` (rviz's shape: a shaft of shaft_diameter, a cone of head_diameter and head_length),
// mapped by `transform`. Nothing for a zero-length arrow.
void appendArrow(Scene& scene, const Eigen::Affine3d& transform, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                 double shaft_diameter, double head_diameter, double head_length, const Rgba& colour);

}  // namespace kt_bringup::render
