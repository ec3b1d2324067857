// Parameters of limb_state_assembler, loaded once from its private namespace at start-up and validated as a whole,
// in the style of the other nodes' (limb_sim_parameters.hpp, inverse_node_parameters.hpp).
#pragma once

#include "limb_state_assembler.hpp"

#include "kt_cosserat_sim/ros_parameter_reader.hpp"

#include <optional>
#include <string>

namespace kt_bringup {
namespace sensors {

struct AssemblerParameters {
  AssemblerOptions options;
  double tf_timeout = 0.0;  // s a marker pose may wait for its transform; short, it runs in the subscriber callback
  int queue_size = 20;      // messages per input that the approximate-time pairing holds

  std::optional<std::string> validate() const;
};

using ParameterError = kt_cosserat_sim::ros_params::ParameterError;

/// Reads every parameter from `private_nh` (absent ones keep the defaults), warns about unknown keys (typos) and
/// throws ParameterError on a parameter of the wrong type, an unknown tension_source or a set that fails validate().
AssemblerParameters loadFromROS(const ros::NodeHandle& private_nh);

const char* toString(TensionSource source);

}  // namespace sensors
}  // namespace kt_bringup
