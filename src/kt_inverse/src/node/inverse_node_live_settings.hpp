// The parameters of kt_inverse_node that change while it runs (dynamic_reconfigure, cfg/InverseNode.cfg), and the
// ROS-free rule that turns a requested set into the node's new parameters or says why not. The node's validation
// (InverseNodeParameters::validateValues) stays authoritative: a set it refuses changes nothing.
#pragma once

#include "inverse_node_parameters.hpp"

#include <optional>
#include <string>
#include <vector>

namespace kt_inverse {
namespace inverse_node {

/// What cfg/InverseNode.cfg holds, with its names.
struct LiveSettings {
  double tolerance = 0.0;  // m
  int steps_per_waypoint = 1;
  bool refine = true;
  std::string redundancy;          // "min_tension", "min_change" or "pretension" (then at `pretension`)
  double pretension = 0.0;         // N
  double feedback_gain = 0.0;      // ~feedback/gain
  double feedback_max_step = 0.0;  // N, ~feedback/max_step
};

/// The live settings of `parameters`.
LiveSettings liveSettings(const InverseNodeParameters& parameters);

struct LiveChange {
  InverseNodeParameters parameters;    // the new set (`current` when refused or unchanged)
  std::vector<std::string> changes;    // one "name old -> new" per changed setting, in LiveSettings' order
  std::optional<std::string> refused;  // why the requested set was refused (then `changes` is empty)
};

/// `current` with the settings of `requested`: refused, changing nothing, for an unknown redundancy objective, a set
/// that validateValues() refuses (e.g. a pretension above max_tension, a gain of 0), or a switch of `refine` with an
/// IK model that has tendon friction (its friction state would not know the commands sent without refinement: that
/// switch needs a restart).
LiveChange applyLiveSettings(const InverseNodeParameters& current, const LiveSettings& requested);

}  // namespace inverse_node
}  // namespace kt_inverse
