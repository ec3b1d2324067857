// kt_train's configuration: a YAML map of key: value (src/kt_inverse/config/*.yaml), no libtorch here.
#pragma once

#include <map>
#include <string>

namespace kt_inverse {
namespace trainer {

struct TrainConfig {
  std::string name;              // file stem, e.g. "paper_window"
  std::string model = "window";  // window (paper KT, learned positions) | stream (KT-stream, ALiBi) | ffnn
  // GPT
  int n_layer = 12;
  int n_head = 8;
  int n_embd = 128;
  int block_size = 25;     // N: window length (window) / attention band width (stream)
  int seq_len = 0;         // stream: training sequence length in steps (0 = the whole episode)
  int window_stride = 25;  // window: start of consecutive windows within an episode, in steps
  // FFNN
  int hidden = 256;
  // optimisation
  int epochs = 200;
  int batch_size = 64;
  double lr = 3e-4;
  double min_lr = 3e-5;           // cosine schedule floor
  double warmup_fraction = 0.02;  // share of all optimiser steps with linear warm-up
  double weight_decay = 0.1;      // AdamW, on matrices only (not biases, LayerNorms, embeddings of positions)
  double beta1 = 0.9;
  double beta2 = 0.95;
  double grad_clip = 1.0;  // global gradient-norm clip (0 = none)
  // loss: the MSE of the normalised tensions in the orthonormal basis of the pair differences (T1 - T3)/sqrt2,
  // (T2 - T4)/sqrt2 and the common modes (T1 + T3)/sqrt2, (T2 + T4)/sqrt2, each group weighted (tension_loss.hpp);
  // both 1 (the default) is the plain MSE of loss (7), computed as before; each in [0, 1000], not both 0
  double loss_pair_weight = 1.0;
  double loss_common_weight = 1.0;
  // data
  int max_train_episodes = 0;  // 0 = all train episodes
  int max_train_windows = 0;   // 0 = all
  // run
  unsigned long long seed = 1;
  int threads = 2;
};

// Parses one YAML document, a map of the keys below to single values (an empty document: the defaults); malformed
// YAML, a document that is not a map, a duplicate or unknown key, a list, map or empty value and a bad value throw
// std::runtime_error naming `origin` and the line. At most 64 KiB.
TrainConfig parseTrainConfig(const std::string& text, const std::string& origin);
// parseTrainConfig of a regular file (a FIFO, a device or a folder is refused); the name is the file's stem.
TrainConfig loadTrainConfig(const std::string& path);
// The checks across keys (n_embd a multiple of n_head, not both loss weights 0), after every --set too; throws
// std::runtime_error naming `origin`.
void validateTrainConfig(const TrainConfig& config, const std::string& origin);
// Whether the loss is weighted (a loss weight other than 1), i.e. not the plain MSE.
bool weightedLoss(const TrainConfig& config);
// `name` without '/' and without ".yaml": the file <config_dir>/<name>.yaml; otherwise a path.
std::string resolveConfigPath(const std::string& name_or_path, const std::string& config_dir);
// Applies one "key=value" override (command line --set).
void applyOverride(TrainConfig& config, const std::string& key_value);
std::string describe(const TrainConfig& config);
// Every key as `key: value` lines (the YAML of config/; doubles with 17 significant digits), so that
// parseTrainConfig(toConfigText(c)) gives c back (all but the name): what kt_train stores in the weights file's
// "training_config" metadata.
std::string toConfigText(const TrainConfig& config);

}  // namespace trainer
}  // namespace kt_inverse
