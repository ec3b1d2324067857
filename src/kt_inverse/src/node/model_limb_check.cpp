#include "model_limb_check.hpp"

#include "kt_inverse/weights_file.hpp"

#include <algorithm>

namespace kt_inverse {
namespace inverse_node {

ModelLimbCheck checkModelLimb(const std::map<std::string, std::string>& metadata,
                              const kt_cosserat_sim::LimbModel& ik_model, const std::string& model_path) {
  ModelLimbCheck check;
  const auto limb = metadata.find(kLimbMetadataKey);
  if (limb == metadata.end()) {
    check.message = "model " + model_path +
                    " records no limb (trained before the weights file recorded one, or on a dataset without one): "
                    "cannot check that it was trained for the IK model's limb (~model/); kt_weights_info --set-limb "
                    "stamps one";
    return check;
  }
  kt_cosserat_sim::LimbModel trained;
  try {
    trained = kt_cosserat_sim::parseLimbYaml(limb->second, model_path + " (metadata limb)").model;
  } catch (const kt_cosserat_sim::LimbFileError& e) {
    check.message = std::string(
                        "the limb recorded in the model cannot be read, so it cannot be checked against the "
                        "IK model's (~model/): ") +
                    e.what();
    return check;
  }
  check.differences = kt_cosserat_sim::compareLimbModels(trained, ik_model);
  if (check.differences.empty()) {
    check.result = ModelLimbCheck::Result::kSame;
    check.message = "model " + model_path + " was trained for the IK model's limb (~model/)";
    return check;
  }
  check.result = ModelLimbCheck::Result::kDifferent;
  check.message = "model " + model_path + " was trained for another limb than the IK model's (~model/): " +
                  std::to_string(check.differences.size()) + " parameter(s) differ:";
  const std::string lines = kt_cosserat_sim::describeDifferences(check.differences, "model", "IK model");
  for (std::size_t start = 0, end; start < lines.size(); start = end + 1) {
    end = std::min(lines.find('\n', start), lines.size());
    check.message += "\n  " + lines.substr(start, end - start);
  }
  return check;
}

}  // namespace inverse_node
}  // namespace kt_inverse
