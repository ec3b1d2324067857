// Whether kt_inverse_node's learned model was trained for the limb its IK model describes (~model/): the weights
// file's "limb" metadata (weights format 2, docs/kt_weights_format.md) against the IK model, parameter by parameter.
// A model trained for another limb still runs (the refinement and the closed-loop correction work on the IK model),
// but its guesses are those of the other limb: the node says so at start-up and on /diagnostics. ROS-free.
#pragma once

#include "kt_cosserat_sim/limb_file.hpp"

#include <map>
#include <string>
#include <vector>

namespace kt_inverse {
namespace inverse_node {

struct ModelLimbCheck {
  enum class Result {
    kSame,       // the model's limb is the IK model's
    kDifferent,  // `differences` lists every parameter that differs (model = a, IK model = b)
    kUnknown,    // the file records no limb, or one that cannot be read: nothing to compare
  };
  Result result = Result::kUnknown;
  std::vector<kt_cosserat_sim::LimbParameterDifference> differences;
  // For the log and /diagnostics: one line; for kDifferent followed by describeDifferences' lines, indented.
  std::string message;
};

/// Compares the limb in `metadata` (the weights file's, from `model_path`) with `ik_model`.
ModelLimbCheck checkModelLimb(const std::map<std::string, std::string>& metadata,
                              const kt_cosserat_sim::LimbModel& ik_model, const std::string& model_path);

}  // namespace inverse_node
}  // namespace kt_inverse
