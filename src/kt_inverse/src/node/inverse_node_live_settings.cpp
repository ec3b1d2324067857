#include "inverse_node_live_settings.hpp"

#include <algorithm>
#include <iterator>
#include <sstream>
#include <utility>

namespace kt_inverse {
namespace inverse_node {
namespace {

// The objectives as cfg/InverseNode.cfg names them (its enum; the level of "pretension" is its own setting).
const std::pair<Redundancy, const char*> kObjectives[] = {{Redundancy::kMinTension, "min_tension"},
                                                          {Redundancy::kMinChange, "min_change"},
                                                          {Redundancy::kPretension, "pretension"}};

template <typename T>
void compare(std::vector<std::string>& changes, const char* name, const T& before, const T& after) {
  if (before == after) return;
  std::ostringstream out;
  out << std::boolalpha << name << " " << before << " -> " << after;
  changes.push_back(out.str());
}

}  // namespace

LiveSettings liveSettings(const InverseNodeParameters& p) {
  LiveSettings s;
  s.tolerance = p.tolerance;
  s.steps_per_waypoint = p.steps_per_waypoint;
  s.refine = p.refine;
  for (const auto& [objective, name] : kObjectives) {
    if (objective == p.refiner.redundancy) s.redundancy = name;
  }
  s.pretension = p.refiner.pretension;
  s.feedback_gain = p.feedback.gain;
  s.feedback_max_step = p.feedback.max_step;
  return s;
}

LiveChange applyLiveSettings(const InverseNodeParameters& current, const LiveSettings& requested) {
  LiveChange result{current, {}, std::nullopt};
  InverseNodeParameters p = current;
  p.tolerance = requested.tolerance;
  p.steps_per_waypoint = requested.steps_per_waypoint;
  p.refine = requested.refine;
  const auto objective = std::find_if(std::begin(kObjectives), std::end(kObjectives),
                                      [&](const auto& entry) { return requested.redundancy == entry.second; });
  if (objective == std::end(kObjectives)) {
    result.refused = "redundancy = '" + requested.redundancy + "' must be 'min_tension', 'min_change' or 'pretension'";
    return result;
  }
  p.refiner.redundancy = objective->first;
  p.refiner.pretension = requested.pretension;
  p.feedback.gain = requested.feedback_gain;
  p.feedback.max_step = requested.feedback_max_step;
  if (p.refine != current.refine && current.model.tendon_friction > 0.0) {
    std::ostringstream out;
    out << "refine cannot be switched while the node runs: its IK model has tendon friction (model/tendon_friction "
        << current.model.tendon_friction
        << "), whose friction state would not follow the commands sent meanwhile; restart the node with ~refine "
        << (p.refine ? "true" : "false");
    result.refused = out.str();
    return result;
  }
  if (const auto problem = p.validateValues()) {
    result.refused = *problem;
    return result;
  }
  const LiveSettings before = liveSettings(current), after = liveSettings(p);
  compare(result.changes, "tolerance", before.tolerance, after.tolerance);
  compare(result.changes, "steps_per_waypoint", before.steps_per_waypoint, after.steps_per_waypoint);
  compare(result.changes, "refine", before.refine, after.refine);
  compare(result.changes, "redundancy", before.redundancy, after.redundancy);
  compare(result.changes, "pretension", before.pretension, after.pretension);
  compare(result.changes, "feedback_gain", before.feedback_gain, after.feedback_gain);
  compare(result.changes, "feedback_max_step", before.feedback_max_step, after.feedback_max_step);
  result.parameters = p;
  return result;
}

}  // namespace inverse_node
}  // namespace kt_inverse
