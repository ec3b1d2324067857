// Parameters of limb_sim_node: the limb model and solver options of the library plus the node's rates and frames.
// Loaded once from the node's private namespace at start-up and validated as a whole (see loadFromROS).
#pragma once

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/limb_parameters.hpp"
#include "kt_cosserat_sim/ros_parameter_reader.hpp"
#include "kt_cosserat_sim/sensor_outputs.hpp"

#include <optional>
#include <stdexcept>
#include <string>

namespace kt_cosserat_sim {
namespace limb_sim {

struct LimbSimParameters {
  LimbModel model;       // geometry, material, environment, axial law, max_tension
  SolverOptions solver;  // nodes, tolerance, max_iterations, min_stretch
  SolverKind solver_kind = SolverKind::kTwoStage;
  double publish_rate = 20.0;  // Hz at which the last state is republished; 0: only on commands
  std::string world_frame = "world";
  std::string base_frame = "limb_base";
  std::string tip_frame = "limb_tip";
  int tube_sides = 16;  // vertices around the rod's marker tube
  // Sensor-like outputs of the real-limb path (kt/mocap/tip, kt/tendon_states; sensor_outputs.hpp), off by default.
  MocapOptions mocap;
  TendonStateOptions tendon_states;
  // joint_states (sensor_msgs/JointState): the URDF's tendon joints, effort = the applied tensions, with every state.
  bool joint_states = true;

  // Describes the first problem found, or nothing when the set is usable (the library's validate() included).
  std::optional<std::string> validate() const;
};

// A parameter that is present but unusable (wrong type, unknown enum value, wrong list length).
using ParameterError = ros_params::ParameterError;

// Reads every parameter from `private_nh` (absent ones keep the defaults, which are the library's defaults and the
// specification), warns about keys it does not know (typos), and throws ParameterError on a present parameter of
// the wrong type or on a set that fails validate().
LimbSimParameters loadFromROS(const ros::NodeHandle& private_nh);

// The parameter that holds a limb file's text (the launch files' <param name="limb_yaml" type="str"
// textfile="..."/>): read by the tools' own reader (parseLimbYaml), so that a node and kt_forward see the same limb.
// rosparam's load of the file would keep only the last of two sections of one name, where the tools merge them.
inline constexpr const char* kLimbYamlParameter = "limb_yaml";

// Reads the limb model and its solver under `prefix` ("" here; "model/" for kt_inverse_node's IK model, which is
// configured apart from the simulated limb): from `prefix`limb_yaml, a limb file's text, when it is set; else from
// the keys of a limb file as parameters (kt_cosserat_sim/docs/limb_file.md; the field list of limb_file_fields.hpp,
// which the file reader walks too). Absent keys keep the values passed in. Throws ParameterError for a limb_yaml
// that parseLimbYaml refuses (its message), a limb_yaml beside limb keys (the limb given twice), a present key of the
// wrong type or an unknown axial law / solver method. Keys are not validated: the caller validates its whole set.
void readLimbModel(ros_params::Reader& r, const ros::NodeHandle& private_nh, const std::string& prefix,
                   LimbModel& model, SolverOptions& solver, SolverKind& solver_kind);

// The parameter set as YAML (exact decimal values): the limb file (toLimbYaml, kt_cosserat_sim/config/limb.yaml's layout),
// then the node's own keys (config/limb_sim.yaml's), e.g. to print the defaults: `limb_sim_node --print-defaults`.
std::string toYaml(const LimbSimParameters& parameters);

const char* toString(SolverKind kind);
const char* toString(AxialLaw law);

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
