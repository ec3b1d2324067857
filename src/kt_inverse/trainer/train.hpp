// kt_train's training run (the libtorch part lives in train.cpp; this header has no torch types).
#pragma once

#include <string>
#include <vector>

#include "kt_common/output_file.hpp"
#include "train_config.hpp"

namespace kt_inverse {
namespace trainer {

struct TrainOptions {
  TrainConfig config;
  std::string data;             // kt_dataset HDF5 file
  std::string out_dir;          // checkpoint.pt, loss_history.csv, <config name>.ktw
  std::string weights;          // export path; default <out_dir>/<config name>.ktw
  bool resume = false;          // continue from <out_dir>/checkpoint.pt
  int max_epochs_this_run = 0;  // stop after this many epochs in this invocation (0 = until config.epochs)
  bool quiet = false;
  std::string config_path;  // the configuration file read (an input: no output may be it)
};

// Where the weights are exported: options.weights, or <out_dir>/<config name>.ktw.
inline std::string weightsPath(const TrainOptions& options) {
  return options.weights.empty() ? options.out_dir + "/" + options.config.name + ".ktw" : options.weights;
}

// The files a run writes: <out_dir>/checkpoint.pt, loss_history.csv, loss_history.png and weightsPath().
std::vector<std::string> trainOutputPaths(const TrainOptions& options);

// One of them under the tools' file-writing rules (kt_common/output_file.hpp): written through a temporary file
// of a unique name, never a device, a FIFO, a symbolic link, the dataset, the configuration file or another of the
// outputs; missing folders created; an existing file replaced only when `replace` (kt_train: --resume or --force;
// during the run: always, the files are the run's own).
kt_common::OutputTarget trainOutput(const TrainOptions& options, const std::string& path, bool replace);

struct EpochRecord {
  int epoch = 0;            // 0: before training
  double train_loss = 0.0;  // mean over the epoch's batches (normalised MSE, loss (7)); NaN for epoch 0
  double test_loss = 0.0;   // over the test split, after the epoch
  double seconds = 0.0;
  double lr = 0.0;
};

// The BLAS libraries mapped into this process (from /proc/self/maps), e.g. ".../openblas-openmp/libblas.so.3".
std::vector<std::string> loadedBlasLibraries();

// Trains (or resumes), writes the checkpoint and the loss history CSV each epoch, the weights file at the end, then
// has scripts/kt_plot_loss_history draw the loss history (a figure not drawn throws, after the rest is written).
// Returns the whole history (resumed runs include the earlier epochs). Throws std::runtime_error on errors.
std::vector<EpochRecord> runTraining(const TrainOptions& options);

}  // namespace trainer
}  // namespace kt_inverse
