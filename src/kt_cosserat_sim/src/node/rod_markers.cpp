#include "rod_markers.hpp"

#include "kt_cosserat_sim/ros_markers.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace kt_cosserat_sim {
namespace limb_sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

using ros_markers::baseMarker;
using ros_markers::rgba;
using ros_markers::toPoint;

class Shader {
 public:
  Shader(const RodMarkerOptions& options) : options_(options), light_(options.light_direction.normalized()) {}
  std_msgs::ColorRGBA operator()(const Eigen::Vector3d& normal) const {
    const double diffuse = std::max(0.0, normal.dot(light_));
    const double k = options_.ambient + (1.0 - options_.ambient) * diffuse;
    const auto& c = options_.tube_rgba;
    return rgba(static_cast<float>(k * c[0]), static_cast<float>(k * c[1]), static_cast<float>(k * c[2]), c[3]);
  }

 private:
  const RodMarkerOptions& options_;
  Eigen::Vector3d light_;
};

visualization_msgs::Marker makeTube(const RodSolution& shape, const LimbGeometry& g, const std_msgs::Header& header,
                                    const RodMarkerOptions& options) {
  visualization_msgs::Marker tube = baseMarker(header, kTubeNamespace, 0, visualization_msgs::Marker::TRIANGLE_LIST);
  const std::size_t nodes = shape.p.size();
  const int sides = std::max(3, options.tube_sides);
  if (nodes < 2 || shape.R.size() != nodes || shape.s.size() != nodes) return tube;
  const double dr_ds = 0.5 * (g.tip_diameter - g.base_diameter) / g.length;
  const Shader shade(options);

  // Ring vertices and outward normals; the normal leans back along the axis by the taper's slope.
  std::vector<Eigen::Vector3d> vertex(nodes * sides), normal(nodes * sides);
  for (std::size_t k = 0; k < nodes; ++k) {
    const Eigen::Matrix3d& R = shape.R[k];
    const double radius = 0.5 * (g.base_diameter + (g.tip_diameter - g.base_diameter) * shape.s[k] / g.length);
    for (int j = 0; j < sides; ++j) {
      const double theta = 2.0 * kPi * j / sides;
      const Eigen::Vector3d radial = std::cos(theta) * R.col(0) + std::sin(theta) * R.col(1);
      vertex[k * sides + j] = shape.p[k] + radius * radial;
      normal[k * sides + j] = (radial - dr_ds * R.col(2)).normalized();
    }
  }
  tube.points.reserve(tubeVertexCount(nodes, sides));
  tube.colors.reserve(tubeVertexCount(nodes, sides));
  auto add = [&](const Eigen::Vector3d& v, const Eigen::Vector3d& n) {
    tube.points.push_back(toPoint(v));
    tube.colors.push_back(shade(n));
  };
  // Mantle: two triangles per quad, counter-clockwise seen from outside (theta runs from d1 to d2, s along d3).
  for (std::size_t k = 0; k + 1 < nodes; ++k) {
    for (int j = 0; j < sides; ++j) {
      const std::size_t a = k * sides + j, b = k * sides + (j + 1) % sides;
      const std::size_t c = a + sides, d = b + sides;
      add(vertex[a], normal[a]);
      add(vertex[b], normal[b]);
      add(vertex[d], normal[d]);
      add(vertex[a], normal[a]);
      add(vertex[d], normal[d]);
      add(vertex[c], normal[c]);
    }
  }
  // End caps: fans around the centre, facing -d3 at the base and +d3 at the tip.
  for (const std::size_t k : {std::size_t{0}, nodes - 1}) {
    const bool tip = k != 0;
    const Eigen::Vector3d n = (tip ? 1.0 : -1.0) * shape.R[k].col(2);
    for (int j = 0; j < sides; ++j) {
      const std::size_t a = k * sides + j, b = k * sides + (j + 1) % sides;
      add(shape.p[k], n);
      add(vertex[tip ? a : b], n);
      add(vertex[tip ? b : a], n);
    }
  }
  return tube;
}

}  // namespace

visualization_msgs::MarkerArray makeRodMarkers(const RodSolution& shape, const LimbModel& model, bool last_converged,
                                               const std_msgs::Header& header, const RodMarkerOptions& options) {
  visualization_msgs::MarkerArray array;
  array.markers.push_back(makeTube(shape, model.geometry, header, options));

  // Tendon i: its own hue, pale when slack, saturated at max_tension.
  static const std::array<std::array<float, 3>, kTendonCount> hue = {
      {{0.90f, 0.10f, 0.10f}, {0.10f, 0.75f, 0.15f}, {0.15f, 0.35f, 0.95f}, {0.95f, 0.80f, 0.05f}}};
  for (int i = 0; i < kTendonCount; ++i) {
    visualization_msgs::Marker line =
        baseMarker(header, kTendonNamespace, i + 1, visualization_msgs::Marker::LINE_STRIP);
    line.scale.x = options.tendon_width;
    const double load = model.max_tension > 0.0 ? std::clamp(shape.tensions(i) / model.max_tension, 0.0, 1.0) : 0.0;
    const float w = static_cast<float>(0.55 * (1.0 - load));  // share of white
    line.color = rgba(hue[i][0] + w * (1.0f - hue[i][0]), hue[i][1] + w * (1.0f - hue[i][1]),
                      hue[i][2] + w * (1.0f - hue[i][2]), 1.0f);
    line.points.reserve(shape.tendon_paths[i].size());
    for (const Eigen::Vector3d& p : shape.tendon_paths[i]) line.points.push_back(toPoint(p));
    array.markers.push_back(line);
  }

  visualization_msgs::Marker tip = baseMarker(header, kTipNamespace, 0, visualization_msgs::Marker::SPHERE);
  if (!shape.p.empty()) tip.pose.position = toPoint(shape.tipPosition());
  tip.scale.x = tip.scale.y = tip.scale.z = options.tip_diameter_factor * model.geometry.tip_diameter;
  tip.color = last_converged ? rgba(0.20f, 0.85f, 0.30f, 1.0f) : rgba(0.95f, 0.10f, 0.10f, 1.0f);
  array.markers.push_back(tip);
  return array;
}

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
