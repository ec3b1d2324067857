// kt_train: trains the Kinematics Transformer (paper window model or KT-stream) or the FFNN baseline on a
// kt_dataset HDF5 file with libtorch and exports the kt_inverse weights file.
//
//   kt_train --config paper_window --data kt_dataset.h5 --out-dir runs/paper_window [--resume] [--epochs-this-run N]
//            [--threads N] [--set key=value ...] [--weights FILE] [--quiet] [--force]
#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "kt_common/cli.hpp"
#include "kt_common/numbers.hpp"
#include "kt_common/output_file.hpp"
#include "figure_script.hpp"
#include "train.hpp"

#ifndef KT_TRAIN_CONFIG_DIR
#define KT_TRAIN_CONFIG_DIR "config"
#endif

namespace {

const char* kUsage =
    "usage: kt_train --config NAME|FILE --data DATASET.h5 --out-dir DIR [options]\n"
    "  --config NAME|FILE   a configuration: a name in " KT_TRAIN_CONFIG_DIR
    " (paper_window, paper_stream, ffnn, ci_small) or a .yaml path\n"
    "  --data FILE          kt_dataset HDF5 file (train split for training, test split for the test loss)\n"
    "  --out-dir DIR        checkpoint.pt (each epoch), loss_history.csv, <config>.ktw\n"
    "  --weights FILE       export path instead of DIR/<config>.ktw\n"
    "  --resume             continue from DIR/checkpoint.pt (epoch count, optimizer and schedule continue)\n"
    "  --epochs-this-run N  stop after N epochs in this invocation (resume later)\n"
    "  --threads N          libtorch threads (default: the configuration's, 2)\n"
    "  --set KEY=VALUE      override one configuration key (repeatable)\n"
    "  --quiet              no progress lines\n"
    "  --force              start afresh over an earlier run's files in DIR (without it, and without --resume,\n"
    "                       they are refused before training; devices, FIFOs, symbolic links, the dataset and\n"
    "                       the configuration file always are)\n";

int usageError(const std::string& message) {
  std::fprintf(stderr, "kt_train: %s\n%s", message.c_str(), kUsage);
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace kt_inverse::trainer;
  // libgomp (libtorch's and OpenBLAS-openmp's threads) spins while waiting by default; on a machine that is busy
  // with anything else that slows training down ~8x (measured: 116 s vs 14 s for 20 batches of the paper model).
  // The policy is read when libgomp loads, before main(), so set it and re-execute once. OMP_WAIT_POLICY=ACTIVE
  // in the environment keeps spinning.
  if (std::getenv("OMP_WAIT_POLICY") == nullptr) {
    ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
    ::execv("/proc/self/exe", argv);  // returns only on failure: then go on with the default policy
  }
  std::string config_name, threads;
  std::vector<std::string> overrides;
  TrainOptions opt;
  bool force = false;
  kt_common::cli::ArgParser parser;
  parser.flag("--resume", opt.resume);
  parser.flag("--force", force);
  parser.flag("--quiet", opt.quiet);
  const auto text = [&parser](const std::string& flag, std::string& target) {
    parser.option(flag, [&target](const std::string& value) { target = value; });
  };
  text("--config", config_name);
  text("--data", opt.data);
  text("--out-dir", opt.out_dir);
  text("--weights", opt.weights);
  text("--threads", threads);
  parser.option("--epochs-this-run", [&opt](const std::string& value) {
    const std::optional<int> epochs = kt_common::parseInt(value);
    if (!epochs || *epochs <= 0) throw kt_common::cli::UsageError("--epochs-this-run must be a positive whole number");
    opt.max_epochs_this_run = *epochs;
  });
  parser.option(
      "--set", [&overrides](const std::string& value) { overrides.push_back(value); }, "--set needs key=value");
  parser.unknownMessage([](const std::string& argument) { return "unknown argument '" + argument + "'"; });
  bool help = false;
  const std::string problem = parser.parse(std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc), help);
  if (help) {
    std::printf("%s", kUsage);
    return 0;
  }
  if (!problem.empty()) return usageError(problem);
  if (config_name.empty()) return usageError("--config is required");
  if (opt.data.empty()) return usageError("--data is required");
  if (opt.out_dir.empty()) return usageError("--out-dir is required");
  try {
    // The shipped configurations: the install space's share/kt_inverse/config/train/ for an installed kt_train.
    opt.config_path = resolveConfigPath(
        config_name, kt_inverse::installedOrSource("../../share/kt_inverse/config/train", KT_TRAIN_CONFIG_DIR));
    opt.config = loadTrainConfig(opt.config_path);
    for (const auto& o : overrides) applyOverride(opt.config, o);
    if (!threads.empty()) applyOverride(opt.config, "threads=" + threads);
    validateTrainConfig(opt.config, "the configuration with its --set overrides");
  } catch (const std::exception& e) {
    return usageError(e.what());
  }
  // Checked before the training (minutes to hours): an earlier run's files are replaced only by --resume (which
  // continues them) or --force, and no output may be a device, a FIFO, a symbolic link, the dataset, the
  // configuration file or another output (output_file.hpp's rules; train.cpp writes each through that writer).
  for (const std::string& path : trainOutputPaths(opt)) {
    if (auto problem = kt_common::outputProblem(trainOutput(opt, path, force || opt.resume))) {
      std::fprintf(stderr, "kt_train: %s\n", problem->c_str());
      return 1;
    }
  }
  try {
    runTraining(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kt_train: %s\n", e.what());
    return 1;
  }
  return 0;
}
