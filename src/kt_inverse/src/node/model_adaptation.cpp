#include "model_adaptation.hpp"

#include "kt_cosserat_sim/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace kt_inverse {
namespace inverse_node {
namespace {

namespace cal = kt_cosserat_sim::calibration;

// A refit's Gauss-Newton iterations: it starts from the model in use, which after the first refit is close.
constexpr int kRefitIterations = 20;
// The record's hard bound when no release to rest lets it drop its oldest commands: it then starts again empty.
constexpr int kRecordHardFactor = 4;

const AdaptationOptions& checked(const AdaptationOptions& options) {
  if (const auto problem = validate(options)) throw std::invalid_argument("model adaptation: " + *problem);
  return options;
}

}  // namespace

std::optional<std::string> validate(const AdaptationOptions& options) {
  const int least = cal::kSamplesPerParameter * 2;
  if (options.max_samples < least || options.max_samples > 1000) {
    return "max_samples must be in [" + std::to_string(least) + ", 1000] (got " + std::to_string(options.max_samples) +
           ")";
  }
  return std::nullopt;
}

ModelAdaptation::ModelAdaptation(const kt_cosserat_sim::LimbModel& model, const kt_cosserat_sim::SolverOptions& solver,
                                 const AdaptationOptions& options)
    : solver_(solver), options_(checked(options)) {
  if (const auto problem = kt_cosserat_sim::validate(model))
    throw std::invalid_argument("model adaptation: " + *problem);
  if (const auto problem = kt_cosserat_sim::validate(solver))
    throw std::invalid_argument("model adaptation: " + *problem);
}

void ModelAdaptation::commanded(const Eigen::Vector4d& tensions) {
  if (!options_.enabled) return;
  record_.push_back(Entry{tensions, std::nullopt});
  trim();
}

void ModelAdaptation::measured(const Eigen::Vector3d& tip) {
  if (!options_.enabled || record_.empty() || !tip.allFinite()) return;
  record_.back().tip = tip;
}

void ModelAdaptation::trim() {
  const std::size_t max = static_cast<std::size_t>(options_.max_samples);
  if (record_.size() <= max) return;
  // The newest release to rest that leaves at most max commands: the replay may start there, at rest.
  for (std::size_t start = record_.size() - max; start < record_.size(); ++start) {
    if (record_[start].tensions.isZero(0.0)) {
      record_.erase(record_.begin(), record_.begin() + static_cast<std::ptrdiff_t>(start));
      return;
    }
  }
  if (record_.size() > kRecordHardFactor * max) record_.clear();  // no known state to start from: start again
}

std::vector<Eigen::Vector4d> ModelAdaptation::commands() const {
  std::vector<Eigen::Vector4d> out;
  out.reserve(record_.size());
  for (const Entry& e : record_) out.push_back(e.tensions);
  return out;
}

std::optional<Refit> ModelAdaptation::refit(const kt_cosserat_sim::LimbModel& current) const {
  if (!options_.enabled || record_.size() > static_cast<std::size_t>(options_.max_samples)) return std::nullopt;
  std::vector<cal::Sample> samples;
  samples.reserve(record_.size());
  for (std::size_t k = 0; k < record_.size(); ++k) {
    cal::Sample s;
    s.tensions = record_[k].tensions;
    s.has_tip = record_[k].tip.has_value();
    if (s.has_tip) s.tip = *record_[k].tip;
    s.where = "command " + std::to_string(k + 1);
    samples.push_back(std::move(s));
  }
  const kt_cosserat_sim::LimbFile start{current, solver_, kt_cosserat_sim::SolverKind::kTwoStage};
  cal::CalibrationOptions options;
  options.max_iterations = kRefitIterations;
  // mu with E where the record determines both (enough samples and a release), E alone otherwise.
  for (const char* fit : {"youngs_modulus,tendon_friction", "youngs_modulus"}) {
    options.fit = cal::parseFitList(fit);
    try {
      const cal::CalibrationResult result = cal::calibrate(start, samples, options);
      if (!(result.after.mean < result.before.mean)) return std::nullopt;
      return Refit{result.limb.model, result.before.mean, result.after.mean, fit};
    } catch (const cal::CalibrationError&) {
      // Not determined by this record: try the smaller fit.
    }
  }
  return std::nullopt;
}

}  // namespace inverse_node
}  // namespace kt_inverse
