#include "kt_inverse/default_model.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <optional>
#include <vector>

#include "kt_cosserat_sim/limb_file.hpp"
#include "kt_inverse/maneuver_experience.hpp"
#include "kt_inverse/tension_predictor.hpp"
#include "kt_inverse/weights_file.hpp"

namespace kt_inverse {
namespace {

struct Candidate {
  std::string name;
  std::string path;
  double friction = 0.0;
};

// The friction of the limb the file records, or nothing when it is not a model of `variant` or records no limb
// that can be read (a foreign or damaged file in the folder is no candidate, and no reason to stop).
std::optional<double> trainedFriction(const std::string& path, ModelKind variant) {
  try {
    const WeightsFile w = readWeights(path);
    if (w.kind != variant) return std::nullopt;
    const auto limb = w.metadata.find(kLimbMetadataKey);
    if (limb == w.metadata.end()) return std::nullopt;
    return kt_cosserat_sim::parseLimbYaml(limb->second, path).model.tendon_friction;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

DefaultModel defaultModelFor(const kt_cosserat_sim::LimbModel& limb, ModelKind variant) {
  const std::string fallback = shippedModelPath(variant);
  if (limb.tendon_friction == 0.0) return {fallback, "", true};
  using kt_cosserat_sim::yamlNumber;
  const std::string mu = yamlNumber(limb.tendon_friction);
  std::optional<Candidate> best;
  for (const std::string& name : shippedModelNames()) {
    const std::string path = shippedModelDir() + "/" + name + ".ktw";
    const std::optional<double> friction = trainedFriction(path, variant);
    if (!friction) continue;
    const double distance = std::abs(*friction - limb.tendon_friction);
    const double best_distance = best ? std::abs(best->friction - limb.tendon_friction) : INFINITY;
    if (distance < best_distance || (distance == best_distance && path == fallback))
      best = Candidate{name, path, *friction};
  }
  if (!best)
    return {fallback,
            "the limb has tendon_friction " + mu + ", but no shipped " + variantName(variant) + " model in " +
                shippedModelDir() + " records the limb it was trained for: running " + fallback,
            false};
  const bool exact = best->friction == limb.tendon_friction;
  std::string reason = "model " + best->name + " (" + best->path + "), the shipped " + variantName(variant) +
                       " model trained for tendon_friction " + yamlNumber(best->friction);
  reason += exact ? ", the limb's" : ", the nearest to the limb's " + mu + " (no shipped model was trained for it)";
  return {best->path, reason, exact};
}

std::vector<std::string> shippedExperiencePaths() {
  std::vector<std::string> paths;
  std::error_code error;
  for (std::filesystem::directory_iterator entry(shippedModelDir(), error), end; !error && entry != end;
       entry.increment(error)) {
    const std::string name = entry->path().filename().string();
    if (name.size() > 14 && name.rfind("maneuvers_", 0) == 0 && name.compare(name.size() - 4, 4, ".csv") == 0)
      paths.push_back(entry->path().string());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

LearnedExperience learnExperienceFile(ManeuverPlanner& planner, const std::string& path) {
  std::vector<SolvedManeuver> maneuvers = readExperienceFile(path);
  if (auto problem = planner.learn(maneuvers)) throw ExperienceError(path + ": " + *problem);
  std::string note =
      "maneuver experience " + path + ": " + std::to_string(maneuvers.size()) + " solved maneuvers of this limb";
  return {std::move(maneuvers), std::move(note)};
}

LearnedExperience learnShippedExperience(ManeuverPlanner& planner, const kt_cosserat_sim::LimbModel& limb) {
  if (limb.tendon_friction == 0.0 || !planner.options().enabled) return {};
  std::string problems;
  for (const std::string& path : shippedExperiencePaths()) {
    try {
      return learnExperienceFile(planner, path);
    } catch (const ExperienceError& e) {
      problems += (problems.empty() ? "" : "; ") + std::string(e.what());
    }
  }
  return {{},
          "no shipped maneuver experience is of this limb (" +
              (problems.empty() ? "none in " + shippedModelDir() : problems) + "): the planner starts without"};
}

}  // namespace kt_inverse
