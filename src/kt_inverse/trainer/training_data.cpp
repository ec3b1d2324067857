#include "training_data.hpp"

#include "kt_cosserat_sim/limb_file.hpp"
#include "kt_inverse/weights_file.hpp"

#include <cmath>
#include <stdexcept>

namespace kt_inverse {
namespace trainer {
Episodes readEpisodes(const std::string& path) { return kt_cosserat_sim::cli::readDatasetHdf5(path); }

std::map<std::string, std::string> trainingMetadata(const TrainConfig& config, const std::string& data_path,
                                                    const Episodes& data) {
  std::map<std::string, std::string> m;
  if (!data.limb_yaml.empty()) {
    if (data.limb_yaml.size() > MetadataLimits::kValueLength)  // found before training, not at the export
      throw std::runtime_error(data_path + ": its limb description has " + std::to_string(data.limb_yaml.size()) +
                               " bytes, more than a weights file's metadata value holds (" +
                               std::to_string(MetadataLimits::kValueLength) + ")");
    m[kLimbMetadataKey] = data.limb_yaml;
    m["limb_source"] = "dataset " + data_path;
  }
  m["created_by"] = "kt_train --config " + config.name;
  m["training_config"] = toConfigText(config);
  m["dataset"] = data_path;
  m["dataset_episodes"] = std::to_string(data.episodes);
  return m;
}

std::string resumeLimbProblem(const std::string& checkpoint_limb, const std::string& data_path, const Episodes& data) {
  if (checkpoint_limb.empty() || checkpoint_limb == data.limb_yaml) return "";
  const std::string head = "cannot resume: the checkpoint was trained on data of another limb than " + data_path;
  if (data.limb_yaml.empty()) return head + " (which records none)";
  try {
    const auto differences =
        kt_cosserat_sim::compareLimbModels(kt_cosserat_sim::parseLimbYaml(checkpoint_limb, "checkpoint").model,
                                           kt_cosserat_sim::parseLimbYaml(data.limb_yaml, data_path).model);
    if (differences.empty()) return head + " (its solver options differ)";
    return head + ":\n" + kt_cosserat_sim::describeDifferences(differences, "checkpoint", "dataset");
  } catch (const kt_cosserat_sim::LimbFileError& e) {
    return head + " (" + e.what() + ")";
  }
}

namespace {
bool usable(const Episodes& d, int e, int s) {
  const std::size_t i = static_cast<std::size_t>(e) * d.steps + s;
  if (!d.converged[i]) return false;
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(d.tip_position[i * 3 + k])) return false;
  return true;
}
}  // namespace

Sequences buildSequences(const Episodes& d, int split, int length, int stride, int max_episodes, int max_count) {
  Sequences out;
  out.length = length;
  int used_episodes = 0;
  for (int e = 0; e < d.episodes; ++e) {
    if (d.split[e] != split) continue;
    if (max_episodes > 0 && used_episodes >= max_episodes) break;
    ++used_episodes;
    for (int start = 0; start + length < d.steps; start += stride) {
      bool ok = true;
      for (int s = start; s <= start + length && ok; ++s) ok = usable(d, e, s);
      if (!ok) continue;
      for (int n = 0; n < length; ++n) {
        const std::size_t a = static_cast<std::size_t>(e) * d.steps + start + n, b = a + 1;
        for (int k = 0; k < 3; ++k) out.tokens.push_back(static_cast<float>(d.tip_position[a * 3 + k]));
        for (int k = 0; k < 4; ++k) out.tokens.push_back(static_cast<float>(d.tensions[a * 4 + k]));
        for (int k = 0; k < 3; ++k) out.tokens.push_back(static_cast<float>(d.tip_position[b * 3 + k]));
        for (int k = 0; k < 4; ++k) out.tokens.push_back(0.0f);
        for (int k = 0; k < 4; ++k) out.targets.push_back(static_cast<float>(d.tensions[b * 4 + k]));
      }
      ++out.count;
      if (max_count > 0 && out.count >= max_count) return out;
    }
  }
  return out;
}

Samples buildSamples(const Episodes& d, int split, int max_episodes) {
  Samples out;
  int used_episodes = 0;
  for (int e = 0; e < d.episodes; ++e) {
    if (d.split[e] != split) continue;
    if (max_episodes > 0 && used_episodes >= max_episodes) break;
    ++used_episodes;
    for (int s = 1; s < d.steps; ++s) {
      if (!usable(d, e, s)) continue;
      const std::size_t b = static_cast<std::size_t>(e) * d.steps + s;
      for (int k = 0; k < 3; ++k) out.inputs.push_back(static_cast<float>(d.tip_position[b * 3 + k]));
      for (int k = 0; k < 4; ++k) out.targets.push_back(static_cast<float>(d.tensions[b * 4 + k]));
      ++out.count;
    }
  }
  return out;
}

void columnStats(const std::vector<float>& values, int cols, std::vector<float>& mean, std::vector<float>& stddev) {
  const std::size_t rows = values.size() / cols;
  std::vector<double> sum(cols, 0.0), sq(cols, 0.0);
  for (std::size_t r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) sum[c] += values[r * cols + c];
  mean.assign(cols, 0.0f);
  stddev.assign(cols, 1.0f);
  if (rows == 0) return;
  for (int c = 0; c < cols; ++c) sum[c] /= static_cast<double>(rows);
  for (std::size_t r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const double v = values[r * cols + c] - sum[c];
      sq[c] += v * v;
    }
  for (int c = 0; c < cols; ++c) {
    mean[c] = static_cast<float>(sum[c]);
    stddev[c] = static_cast<float>(std::max(std::sqrt(sq[c] / static_cast<double>(rows)), 1e-8));
  }
}

}  // namespace trainer
}  // namespace kt_inverse
