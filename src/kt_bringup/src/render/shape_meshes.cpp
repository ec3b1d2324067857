#include "shape_meshes.hpp"

#include <algorithm>
#include <cmath>

namespace kt_bringup::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Maps a triangle given in the shape's own frame; normals by the inverse transpose, so that they stay normal.
void addMapped(Scene& scene, const Eigen::Affine3d& transform, const Eigen::Matrix3d& normal_map,
               const std::array<Eigen::Vector3d, 3>& v, const std::array<Eigen::Vector3d, 3>& n, const Rgba& colour) {
  Triangle t;
  for (int k = 0; k < 3; ++k) {
    t.vertex[k] = transform * v[k];
    t.normal[k] = normal_map * n[k];
    t.colour[k] = colour;
  }
  scene.triangles.push_back(t);
}

Eigen::Matrix3d normalMap(const Eigen::Affine3d& transform) { return transform.linear().inverse().transpose(); }

}  // namespace

void appendBox(Scene& scene, const Eigen::Affine3d& transform, const Rgba& colour) {
  const Eigen::Matrix3d nm = normalMap(transform);
  for (int axis = 0; axis < 3; ++axis) {
    for (const double side : {-0.5, 0.5}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero(), u = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
      n[axis] = 2.0 * side;
      u[(axis + 1) % 3] = 0.5;
      w[(axis + 2) % 3] = 0.5;
      w *= 2.0 * side;  // counter-clockwise seen from outside: two-sided lighting takes the winding for the side
      const Eigen::Vector3d c = n * 0.5;
      addMapped(scene, transform, nm, {c - u - w, c + u - w, c + u + w}, {n, n, n}, colour);
      addMapped(scene, transform, nm, {c - u - w, c + u + w, c - u + w}, {n, n, n}, colour);
    }
  }
}

void appendFrustum(Scene& scene, const Eigen::Affine3d& transform, double r0, double r1, const Rgba& colour,
                   int sides) {
  const Eigen::Matrix3d nm = normalMap(transform);
  const double slope = r0 - r1;  // the mantle's normal leans towards the narrow end by this over the unit height
  auto ring = [&](int j, double r, double z) {
    const double a = 2.0 * kPi * j / sides;
    return Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z);
  };
  auto normal = [&](int j) {
    const double a = 2.0 * kPi * j / sides;
    return Eigen::Vector3d(std::cos(a), std::sin(a), slope);
  };
  const Eigen::Vector3d bottom(0, 0, -0.5), top(0, 0, 0.5), down(0, 0, -1), up(0, 0, 1);
  for (int j = 0; j < sides; ++j) {
    const Eigen::Vector3d a0 = ring(j, r0, -0.5), b0 = ring(j + 1, r0, -0.5);
    const Eigen::Vector3d a1 = ring(j, r1, 0.5), b1 = ring(j + 1, r1, 0.5);
    addMapped(scene, transform, nm, {a0, b0, b1}, {normal(j), normal(j + 1), normal(j + 1)}, colour);
    addMapped(scene, transform, nm, {a0, b1, a1}, {normal(j), normal(j + 1), normal(j)}, colour);
    if (r0 > 0.0) addMapped(scene, transform, nm, {bottom, b0, a0}, {down, down, down}, colour);
    if (r1 > 0.0) addMapped(scene, transform, nm, {top, a1, b1}, {up, up, up}, colour);
  }
}

void appendArrow(Scene& scene, const Eigen::Affine3d& transform, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                 double shaft_diameter, double head_diameter, double head_length, const Rgba& colour) {
  const Eigen::Vector3d axis = to - from;
  const double length = axis.norm();
  if (!(length > 0.0)) return;
  const double head = std::clamp(head_length, 0.0, length);
  const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / length);
  auto along = [&](double z0, double z1, double diameter) {
    return Eigen::Affine3d(transform * Eigen::Translation3d(from + axis / length * 0.5 * (z0 + z1)) * turn *
                           Eigen::Scaling(diameter, diameter, z1 - z0));
  };
  if (length - head > 0.0) appendFrustum(scene, along(0.0, length - head, shaft_diameter), 0.5, 0.5, colour);
  if (head > 0.0) appendFrustum(scene, along(length - head, length, head_diameter), 0.5, 0.0, colour);
}

}  // namespace kt_bringup::render
