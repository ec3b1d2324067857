#include "limb_sim_parameters.hpp"

#include <ros/console.h>
#include <ros/node_handle.h>

#include <charconv>
#include <cmath>
#include <sstream>
#include <vector>

namespace kt_cosserat_sim {
namespace limb_sim {
namespace {

using ros_params::Reader;

// Shortest decimal that reads back to `value`, spelled so that YAML 1.1 (PyYAML, roslaunch) reads a float: with a
// dot, and with the exponent's sign that std::to_chars always writes ("1.0e-09", "70000.0").
std::string yamlNumber(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  std::string text(buffer, result.ptr);
  if (text.find_first_of(".en") == std::string::npos) return text + ".0";  // n: nan, inf
  const auto e = text.find('e');
  if (e != std::string::npos && text.find('.') == std::string::npos) text.insert(e, ".0");
  return text;
}

}  // namespace

const char* toString(SolverKind kind) { return kind == SolverKind::kShooting ? "shooting" : "two_stage"; }
const char* toString(AxialLaw law) { return law == AxialLaw::kExtensible ? "extensible" : "inextensible"; }

std::optional<std::string> LimbSimParameters::validate() const {
  if (auto problem = kt_cosserat_sim::validate(model)) return *problem;
  if (auto problem = kt_cosserat_sim::validate(solver)) return *problem;
  if (!std::isfinite(publish_rate) || publish_rate < 0.0) {
    std::ostringstream out;
    out << "publish_rate = " << publish_rate << " must be non-negative and finite (0 disables republishing)";
    return out.str();
  }
  const std::pair<const char*, const std::string*> frames[] = {
      {"world_frame", &world_frame}, {"base_frame", &base_frame}, {"tip_frame", &tip_frame}};
  for (const auto& [name, frame] : frames) {
    if (frame->empty()) return std::string(name) + " must not be empty";
    if (frame->front() == '/') return std::string(name) + " = '" + *frame + "' must not start with '/' (tf2)";
  }
  if (world_frame == base_frame || base_frame == tip_frame || world_frame == tip_frame) {
    return "world_frame, base_frame and tip_frame must be three different frames";
  }
  if (tube_sides < 3) return "markers/tube_sides = " + std::to_string(tube_sides) + " must be at least 3";
  return std::nullopt;
}

std::string toYaml(const LimbSimParameters& p) {
  std::ostringstream out;
  const LimbGeometry& g = p.model.geometry;
  const LimbMaterial& m = p.model.material;
  const Environment& e = p.model.environment;
  out << "geometry:\n"
      << "  length: " << yamlNumber(g.length) << "\n"
      << "  base_diameter: " << yamlNumber(g.base_diameter) << "\n"
      << "  tip_diameter: " << yamlNumber(g.tip_diameter) << "\n"
      << "  tendon_offset_base: " << yamlNumber(g.tendon_offset_base) << "\n"
      << "  tendon_offset_tip: " << yamlNumber(g.tendon_offset_tip) << "\n"
      << "  tendon_angles: [" << yamlNumber(g.tendon_angle[0]) << ", " << yamlNumber(g.tendon_angle[1]) << ", "
      << yamlNumber(g.tendon_angle[2]) << ", " << yamlNumber(g.tendon_angle[3]) << "]\n"
      << "material:\n"
      << "  youngs_modulus: " << yamlNumber(m.youngs_modulus) << "\n"
      << "  poisson_ratio: " << yamlNumber(m.poisson_ratio) << "\n"
      << "  density: " << yamlNumber(m.density) << "\n"
      << "environment:\n"
      << "  fluid_density: " << yamlNumber(e.fluid_density) << "\n"
      << "  gravity: " << yamlNumber(e.gravity) << "\n"
      << "  gravity_direction: [" << yamlNumber(e.gravity_direction.x()) << ", " << yamlNumber(e.gravity_direction.y())
      << ", " << yamlNumber(e.gravity_direction.z()) << "]\n"
      << "axial_law: " << toString(p.model.axial_law) << "\n"
      << "max_tension: " << yamlNumber(p.model.max_tension) << "\n"
      << "solver:\n"
      << "  method: " << toString(p.solver_kind) << "\n"
      << "  nodes: " << p.solver.nodes << "\n"
      << "  tolerance: " << yamlNumber(p.solver.tolerance) << "\n"
      << "  max_iterations: " << p.solver.max_iterations << "\n"
      << "  min_stretch: " << yamlNumber(p.solver.min_stretch) << "\n"
      << "publish_rate: " << yamlNumber(p.publish_rate) << "\n"
      << "world_frame: " << p.world_frame << "\n"
      << "base_frame: " << p.base_frame << "\n"
      << "tip_frame: " << p.tip_frame << "\n"
      << "markers:\n"
      << "  tube_sides: " << p.tube_sides << "\n";
  return out.str();
}

void readLimbModel(ros_params::Reader& r, const ros::NodeHandle& private_nh, const std::string& prefix,
                   LimbModel& model, SolverOptions& solver, SolverKind& solver_kind) {
  LimbGeometry& g = model.geometry;
  r.get(prefix + "geometry/length", g.length);
  r.get(prefix + "geometry/base_diameter", g.base_diameter);
  r.get(prefix + "geometry/tip_diameter", g.tip_diameter);
  r.get(prefix + "geometry/tendon_offset_base", g.tendon_offset_base);
  r.get(prefix + "geometry/tendon_offset_tip", g.tendon_offset_tip);
  double angles[kTendonCount];
  for (int i = 0; i < kTendonCount; ++i) angles[i] = g.tendon_angle[i];
  r.getArray(prefix + "geometry/tendon_angles", angles);
  for (int i = 0; i < kTendonCount; ++i) g.tendon_angle[i] = angles[i];

  LimbMaterial& m = model.material;
  r.get(prefix + "material/youngs_modulus", m.youngs_modulus);
  r.get(prefix + "material/poisson_ratio", m.poisson_ratio);
  r.get(prefix + "material/density", m.density);

  Environment& e = model.environment;
  r.get(prefix + "environment/fluid_density", e.fluid_density);
  r.get(prefix + "environment/gravity", e.gravity);
  double direction[3] = {e.gravity_direction.x(), e.gravity_direction.y(), e.gravity_direction.z()};
  r.getArray(prefix + "environment/gravity_direction", direction);
  e.gravity_direction = Eigen::Vector3d(direction[0], direction[1], direction[2]);

  std::string axial_law = toString(model.axial_law);
  r.get(prefix + "axial_law", axial_law);
  if (axial_law == "inextensible") {
    model.axial_law = AxialLaw::kInextensible;
  } else if (axial_law == "extensible") {
    model.axial_law = AxialLaw::kExtensible;
  } else {
    throw ParameterError("parameter " + private_nh.resolveName(prefix + "axial_law") + " = '" + axial_law +
                         "' must be 'inextensible' or 'extensible'");
  }
  r.get(prefix + "max_tension", model.max_tension);

  std::string method = toString(solver_kind);
  r.get(prefix + "solver/method", method);
  if (method == "two_stage") {
    solver_kind = SolverKind::kTwoStage;
  } else if (method == "shooting") {
    solver_kind = SolverKind::kShooting;
  } else {
    throw ParameterError("parameter " + private_nh.resolveName(prefix + "solver/method") + " = '" + method +
                         "' must be 'two_stage' or 'shooting'");
  }
  r.get(prefix + "solver/nodes", solver.nodes);
  r.get(prefix + "solver/tolerance", solver.tolerance);
  r.get(prefix + "solver/max_iterations", solver.max_iterations);
  r.get(prefix + "solver/min_stretch", solver.min_stretch);
}

LimbSimParameters loadFromROS(const ros::NodeHandle& private_nh) {
  LimbSimParameters p;
  Reader r(private_nh);
  readLimbModel(r, private_nh, "", p.model, p.solver, p.solver_kind);
  r.get("publish_rate", p.publish_rate);
  r.get("world_frame", p.world_frame);
  r.get("base_frame", p.base_frame);
  r.get("tip_frame", p.tip_frame);
  r.get("markers/tube_sides", p.tube_sides);

  for (const std::string& key : r.unknownKeys()) {
    ROS_WARN("limb_sim_node: ignoring unknown parameter %s (typo?)", key.c_str());
  }
  if (auto problem = p.validate()) throw ParameterError("invalid parameters: " + *problem);
  return p;
}

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
