// kt_train's data: the kt_dataset HDF5 file (docs/dataset_format.md) read into memory, windows and samples built
// from it, normalisation statistics from the train split. No libtorch here.
#pragma once

#include "kt_cosserat_sim/dataset_hdf5.hpp"
#include "train_config.hpp"

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace kt_inverse {
namespace trainer {

// The dataset as kt_dataset wrote it, read by kt_dataset's own reader (shapes checked, allocation bounded).
using Episodes = kt_cosserat_sim::cli::Dataset;

Episodes readEpisodes(const std::string& path);  // throws std::runtime_error naming the file

constexpr int kTokenSize = 14;    // [r(3), T(4), r_d(3), T_d(4) masked = 0]
constexpr int kFeatureSize = 10;  // unmasked token features
constexpr int kOutputSize = 4;

// A set of sequences of `length` tokens: token n = [r(n), T(n), r(n+1), 0 0 0 0], target T(n+1) (raw SI units).
struct Sequences {
  int count = 0;
  int length = 0;
  std::vector<float> tokens;   // [count, length, 14]
  std::vector<float> targets;  // [count, length, 4]
};

// Runs of `length` consecutive transitions inside one episode of the given split (0 train, 1 test), starting every
// `stride` steps; a run touching a step that did not converge is skipped. max_episodes/max_count 0 = no limit.
Sequences buildSequences(const Episodes& data, int split, int length, int stride, int max_episodes = 0,
                         int max_count = 0);

// FFNN samples: input r(n+1) (3), target T(n+1) (4), every converged transition of the split.
struct Samples {
  int count = 0;
  std::vector<float> inputs;   // [count, 3]
  std::vector<float> targets;  // [count, 4]
};
Samples buildSamples(const Episodes& data, int split, int max_episodes = 0);

// The weights file's metadata of a model trained with `config` on the dataset `data_path` (docs/kt_weights_format.md,
// "Metadata"): limb (the dataset's limb_yaml) and limb_source when the dataset records a limb, created_by,
// training_config, dataset, dataset_episodes. Throws std::runtime_error for a limb too long for the metadata.
std::map<std::string, std::string> trainingMetadata(const TrainConfig& config, const std::string& data_path,
                                                    const Episodes& data);

// Why a run trained on a dataset of limb `checkpoint_limb` cannot go on with `data` (another limb: the parameters
// that differ), or "" when it can (the same limb, or a checkpoint that recorded none). Both are toLimbYaml texts,
// possibly empty.
std::string resumeLimbProblem(const std::string& checkpoint_limb, const std::string& data_path, const Episodes& data);

// Mean and population standard deviation (floored at 1e-8) of each column of a row-major [rows, cols] array.
void columnStats(const std::vector<float>& values, int cols, std::vector<float>& mean, std::vector<float>& stddev);

}  // namespace trainer
}  // namespace kt_inverse
