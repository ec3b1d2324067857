// The parameters of limb_sim_node that change while it runs (dynamic_reconfigure, cfg/LimbSim.cfg), and the ROS-free
// rule that turns a requested set into the node's new parameters or says why not. The node's validation
// (LimbSimParameters::validate) stays authoritative: a set it refuses changes nothing.
#pragma once

#include "kt_cosserat_sim/limb_sim_parameters.hpp"

#include <optional>
#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace limb_sim {

/// What cfg/LimbSim.cfg holds, with its names.
struct LimbSimLiveSettings {
  double publish_rate = 0.0;     // Hz, ~publish_rate
  double mocap_noise_std = 0.0;  // m, ~mocap/noise_std
};

/// The live settings of `parameters`.
LimbSimLiveSettings liveSettings(const LimbSimParameters& parameters);

struct LimbSimLiveChange {
  LimbSimParameters parameters;        // the new set (`current` when refused or unchanged)
  std::vector<std::string> changes;    // one "name old -> new" per changed setting
  std::optional<std::string> refused;  // why the requested set was refused (then `changes` is empty)
};

/// `current` with the settings of `requested`, or refused, changing nothing, when validate() refuses the set. A noise
/// change while the mocap output is off is accepted and says that it has no effect.
LimbSimLiveChange applyLiveSettings(const LimbSimParameters& current, const LimbSimLiveSettings& requested);

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
