#include "kt_cosserat_sim/limb_sim_parameters.hpp"

#include "kt_cosserat_sim/limb_file.hpp"
#include "kt_cosserat_sim/limb_file_fields.hpp"

#include <ros/console.h>
#include <ros/node_handle.h>

#include <cmath>
#include <sstream>
#include <vector>

namespace kt_cosserat_sim {
namespace limb_sim {
namespace {

using ros_params::Reader;

}  // namespace

// The names of the limb file (limb_file_fields.hpp).
const char* toString(SolverKind kind) { return nameOf(kind, kSolverKindNames); }
const char* toString(AxialLaw law) { return nameOf(law, kAxialLawNames); }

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
  if (auto problem = limb_sim::validate(mocap)) return *problem;
  if (!mocap.frame.empty() && mocap.frame != world_frame && mocap.frame != base_frame) {
    return "mocap/frame = '" + mocap.frame + "' must be world_frame or base_frame (empty: world_frame)";
  }
  if (auto problem = limb_sim::validate(tendon_states)) return *problem;
  return std::nullopt;
}

std::string toYaml(const LimbSimParameters& p) {
  std::ostringstream out;
  out << toLimbYaml(LimbFile{p.model, p.solver, p.solver_kind}) << "publish_rate: " << yamlNumber(p.publish_rate)
      << "\n"
      << "world_frame: " << p.world_frame << "\n"
      << "base_frame: " << p.base_frame << "\n"
      << "tip_frame: " << p.tip_frame << "\n"
      << "markers:\n"
      << "  tube_sides: " << p.tube_sides << "\n"
      << "mocap:\n"
      << "  enabled: " << (p.mocap.enabled ? "true" : "false") << "\n"
      << "  rate: " << yamlNumber(p.mocap.rate) << "\n"
      << "  noise_std: " << yamlNumber(p.mocap.noise_std) << "\n"
      << "  delay: " << yamlNumber(p.mocap.delay) << "\n"
      << "  seed: " << p.mocap.seed << "\n"
      << "  frame: \"" << p.mocap.frame << "\"\n"
      << "  marker_offset: [" << yamlNumber(p.mocap.marker_offset.x()) << ", " << yamlNumber(p.mocap.marker_offset.y())
      << ", " << yamlNumber(p.mocap.marker_offset.z()) << "]\n"
      << "tendon_states:\n"
      << "  enabled: " << (p.tendon_states.enabled ? "true" : "false") << "\n"
      << "  rate: " << yamlNumber(p.tendon_states.rate) << "\n"
      << "joint_states:\n"
      << "  enabled: " << (p.joint_states ? "true" : "false") << "\n";
  return out.str();
}

namespace {

// readLimbModel's visitor of the limb file's fields (limb_file_fields.hpp): each key under the prefix, read from the
// parameter server.
class RosFieldReader {
 public:
  RosFieldReader(ros_params::Reader& reader, const ros::NodeHandle& nh, const std::string& prefix)
      : reader_(reader), nh_(nh), prefix_(prefix) {}
  void real(const char* key, double& value) { reader_.get(prefix_ + key, value); }
  void integer(const char* key, int& value) { reader_.get(prefix_ + key, value); }
  void reals(const char* key, double* values, std::size_t n) { reader_.getArray(prefix_ + key, values, n); }
  template <typename Enum, std::size_t N>
  void choice(const char* key, Enum& value, const EnumName<Enum> (&names)[N]) {
    std::string name = nameOf(value, names);
    reader_.get(prefix_ + key, name);
    std::string allowed;
    for (std::size_t i = 0; i < N; ++i) {
      if (name == names[i].name) {
        value = names[i].value;
        return;
      }
      allowed += (i == 0 ? "'" : i + 1 == N ? " or '" : ", '") + std::string(names[i].name) + "'";
    }
    throw ParameterError("parameter " + nh_.resolveName(prefix_ + key) + " = '" + name + "' must be " + allowed);
  }

 private:
  ros_params::Reader& reader_;
  const ros::NodeHandle& nh_;
  const std::string& prefix_;
};

// The limb keys set on the parameter server beside a limb_yaml text.
class PresentKeys {
 public:
  PresentKeys(const ros::NodeHandle& nh, const std::string& prefix) : nh_(nh), prefix_(prefix) {}
  template <typename... Rest>
  void real(const char* key, Rest&&...) {
    check(key);
  }
  template <typename... Rest>
  void integer(const char* key, Rest&&...) {
    check(key);
  }
  template <typename... Rest>
  void reals(const char* key, Rest&&...) {
    check(key);
  }
  template <typename... Rest>
  void choice(const char* key, Rest&&...) {
    check(key);
  }
  std::string list;

 private:
  void check(const char* key) {
    if (nh_.hasParam(prefix_ + key)) list += (list.empty() ? "" : ", ") + nh_.resolveName(prefix_ + key);
  }
  const ros::NodeHandle& nh_;
  const std::string& prefix_;
};

}  // namespace

void readLimbModel(ros_params::Reader& r, const ros::NodeHandle& private_nh, const std::string& prefix,
                   LimbModel& model, SolverOptions& solver, SolverKind& solver_kind) {
  const std::string text_key = prefix + kLimbYamlParameter;
  std::string text;
  r.get(text_key, text);
  if (!private_nh.hasParam(text_key)) {
    visitLimbFields(model, solver, solver_kind, RosFieldReader(r, private_nh, prefix));
    return;
  }
  PresentKeys present(private_nh, prefix);
  visitLimbFields(model, solver, solver_kind, present);
  if (!present.list.empty()) {
    throw ParameterError("the limb is given twice: as the limb file " + private_nh.resolveName(text_key) +
                         " and as the parameters " + present.list + " (give one of the two)");
  }
  try {
    const LimbFile limb = parseLimbYaml(text, "limb file " + private_nh.resolveName(text_key));
    model = limb.model;
    solver = limb.solver;
    solver_kind = limb.solver_kind;
  } catch (const LimbFileError& e) {
    throw ParameterError(e.what());
  }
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
  r.get("mocap/enabled", p.mocap.enabled);
  r.get("mocap/rate", p.mocap.rate);
  r.get("mocap/noise_std", p.mocap.noise_std);
  // The live parameters' server (cfg/LimbSim.cfg) names it mocap_noise_std; a restarted node reads mocap/noise_std,
  // which the server keeps in step.
  r.expect("mocap_noise_std");
  r.get("mocap/delay", p.mocap.delay);
  r.get("mocap/seed", p.mocap.seed);
  r.get("mocap/frame", p.mocap.frame);
  double marker_offset[3] = {p.mocap.marker_offset.x(), p.mocap.marker_offset.y(), p.mocap.marker_offset.z()};
  r.getArray("mocap/marker_offset", marker_offset);
  p.mocap.marker_offset = Eigen::Vector3d(marker_offset[0], marker_offset[1], marker_offset[2]);
  r.get("tendon_states/enabled", p.tendon_states.enabled);
  r.get("tendon_states/rate", p.tendon_states.rate);
  r.get("joint_states/enabled", p.joint_states);

  r.requireDictionaries();
  for (const std::string& key : r.unknownKeys()) {
    ROS_WARN("limb_sim_node: ignoring unknown parameter %s (typo?)", key.c_str());
  }
  if (auto problem = p.validate()) throw ParameterError("invalid parameters: " + *problem);
  return p;
}

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
