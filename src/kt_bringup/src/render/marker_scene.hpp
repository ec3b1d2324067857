// A neutral, ROS-free scene for the off-screen renderer: coloured triangles, lines and spheres, in metres, all in
// one frame. marker_conversion.hpp fills it from rviz markers; tests may fill it directly.
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

namespace kt_bringup::render {

struct Rgba {
  float r = 1.0f, g = 1.0f, b = 1.0f, a = 1.0f;
};

// Normals need not be unit length nor point outwards: the renderer normalises them and lights both sides.
struct Triangle {
  std::array<Eigen::Vector3d, 3> vertex;
  std::array<Eigen::Vector3d, 3> normal;
  std::array<Rgba, 3> colour;
};

// Drawn unlit, `width` metres wide at the camera's target distance (at least RenderOptions::min_line_px).
struct Line {
  Eigen::Vector3d a, b;
  Rgba colour_a, colour_b;
  double width = 0.001;
};

// An ellipsoid: the unit sphere mapped by `axes` (its columns are the semi-axes) and moved to `centre`.
struct Sphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Rgba colour;
};

struct Scene {
  std::vector<Triangle> triangles;
  std::vector<Line> lines;
  std::vector<Sphere> spheres;

  bool empty() const { return triangles.empty() && lines.empty() && spheres.empty(); }
  void append(const Scene& other) {
    triangles.insert(triangles.end(), other.triangles.begin(), other.triangles.end());
    lines.insert(lines.end(), other.lines.begin(), other.lines.end());
    spheres.insert(spheres.end(), other.spheres.begin(), other.spheres.end());
  }
};

}  // namespace kt_bringup::render
