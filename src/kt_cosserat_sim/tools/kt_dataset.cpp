// kt_dataset: generates the forward-kinematics dataset to HDF5 and prints the paper's Table I. See dataset_cli.hpp.
#include "kt_cosserat_sim/dataset_cli.hpp"
#include "kt_cosserat_sim/dataset_hdf5.hpp"
#include "table_one.hpp"

#include <unistd.h>

#include <cstdio>
#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  namespace cli = kt_cosserat_sim::cli;
  const std::string program = argc > 0 ? argv[0] : "kt_dataset";
  cli::DatasetArgs args = cli::parseDatasetArgs(std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc));
  if (args.options.help) {
    std::cout << cli::datasetUsage(program);
    return 0;
  }
  if (!args.error.empty()) return kt_common::cli::usageError(std::cerr, program, args.error);
  cli::DatasetOptions& options = args.options;
  cli::DatasetConfig& config = options.config;
  if (auto warning = config.model.accuracyWarning()) {
    std::fprintf(stderr, "%s: warning: %s\n", program.c_str(), warning->c_str());
  }

  // Progress: rewritten in place on a terminal, a line every few seconds otherwise (logs, CI).
  const bool terminal = isatty(STDERR_FILENO) != 0;
  config.progress_interval = terminal ? 0.5 : 5.0;
  cli::ProgressCallback progress;
  if (!options.quiet) {
    progress = [&](int done, int total, double elapsed) {
      const std::string text = cli::formatProgress(done, total, config.steps, elapsed);
      if (terminal) {
        std::fprintf(stderr, "\r\033[K%s: %s%s", program.c_str(), text.c_str(), done == total ? "\n" : "");
      } else {
        std::fprintf(stderr, "%s: %s\n", program.c_str(), text.c_str());
      }
      std::fflush(stderr);
    };
  }

  try {
    if (!options.quiet) {
      std::fprintf(stderr, "%s: %d episodes x %d steps, mode %s, seed %llu, %d thread%s -> %s\n", program.c_str(),
                   config.episodes, config.steps, cli::toString(config.mode),
                   static_cast<unsigned long long>(config.seed), config.threads, config.threads == 1 ? "" : "s",
                   options.out.c_str());
    }
    const cli::Dataset dataset = cli::generateDataset(config, progress);
    cli::writeDatasetHdf5(options.outputTarget(), dataset, config);

    if (dataset.failure_count > 0) {
      std::fprintf(stderr, "%s: warning: %zu of %zu steps did not converge (recorded with converged = 0)\n",
                   program.c_str(), dataset.failure_count,
                   static_cast<std::size_t>(dataset.episodes) * static_cast<std::size_t>(dataset.steps));
      const std::size_t shown = std::min<std::size_t>(dataset.failures.size(), 10);
      for (std::size_t i = 0; i < shown; ++i) {
        const cli::StepFailure& f = dataset.failures[i];
        std::fprintf(stderr, "%s:   episode %d step %d tensions %.17g %.17g %.17g %.17g N: %s\n", program.c_str(),
                     f.episode, f.step, f.tensions(0), f.tensions(1), f.tensions(2), f.tensions(3), f.message.c_str());
      }
      if (dataset.failure_count > shown) std::fprintf(stderr, "%s:   ...\n", program.c_str());
    }

    const std::vector<Eigen::Vector3d> tips = cli::selectTips(dataset, cli::SplitSelection::kTrain);
    std::size_t train_episodes = 0;
    for (std::uint8_t s : dataset.split) train_episodes += s == 0 ? 1 : 0;
    const cli::TableOne table = cli::computeTableOne(tips, dataset.rest_tip);
    std::cout << "Table I: statistics of the training dataset (train split: " << train_episodes << " of "
              << dataset.episodes << " episodes, " << tips.size()
              << " converged steps, rest state included). All results are presented in mm.\n\n"
              << cli::formatTableOne(table) << std::flush;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << '\n';
    return 1;
  }
  return 0;
}
