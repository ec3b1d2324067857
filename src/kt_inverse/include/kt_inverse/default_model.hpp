// The shipped model the tools and the node run when no model is given (kt_ik without --model, kt_evaluate without
// --model, kt_inverse_node with an empty ~model_file), chosen for the limb: a limb with tendon friction gets the
// shipped model of the variant trained for that friction (models/README.md). ROS-free.
#pragma once

#include <string>

#include "kt_cosserat_sim/limb_parameters.hpp"
#include "kt_inverse/maneuver_planner.hpp"
#include "kt_inverse/model_config.hpp"

namespace kt_inverse {

struct DefaultModel {
  std::string path;  ///< the weights file to run
  /// Why this model, for the log (it names the model, the limb's tendon_friction and the model's); empty for a
  /// frictionless limb, whose model is shippedModelPath(variant) as it always was.
  std::string reason;
  bool exact = true;  ///< false: no shipped model of the variant was trained for the limb's friction (the nearest)
};

/// A frictionless limb: shippedModelPath(variant), no file read. A limb with tendon friction: among the shipped
/// models (shippedModelNames()) of `variant` whose weights file records a limb (kt_weights_info shows it), the one
/// trained for the tendon_friction nearest the limb's; a tie goes to shippedModelPath(variant), then to the first
/// name. Files that cannot be read or record no readable limb are not candidates; without any candidate it is
/// shippedModelPath(variant), and the reason says so. Only the friction is compared: the node's model limb check
/// reports every other parameter that differs.
DefaultModel defaultModelFor(const kt_cosserat_sim::LimbModel& limb, ModelKind variant);

/// The shipped maneuver experiences (maneuver_experience.hpp): every maneuvers_<NAME>.csv of shippedModelDir(),
/// sorted; empty when the folder cannot be read (models/README.md lists them and how they were made).
std::vector<std::string> shippedExperiencePaths();

struct LearnedExperience {
  std::vector<SolvedManeuver> maneuvers;  ///< what the planner learned; empty when no file is of its limb
  std::string note;                       ///< for the log: the file and the number of maneuvers, or why none
};

/// Reads the experience file `path` (readExperienceFile) and gives its maneuvers to `planner` (ManeuverPlanner::
/// learn); the note names the file and the number of maneuvers. Throws ExperienceError for a file that cannot be read
/// or whose maneuvers the planner refuses ("<path>: <problem>"; nothing learned then).
LearnedExperience learnExperienceFile(ManeuverPlanner& planner, const std::string& path);

/// Gives `planner` the first shipped experience that it learns (ManeuverPlanner::learn takes only one of its limb);
/// the note names it, or says why none was taken (each file's problem). Reads nothing for a limb without tendon
/// friction or with maneuvers off (an empty note).
LearnedExperience learnShippedExperience(ManeuverPlanner& planner, const kt_cosserat_sim::LimbModel& limb);

}  // namespace kt_inverse
