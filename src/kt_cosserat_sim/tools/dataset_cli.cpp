#include "kt_cosserat_sim/dataset_cli.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace kt_cosserat_sim {
namespace cli {

DatasetArgs parseDatasetArgs(const std::vector<std::string>& args) {
  DatasetArgs result;
  DatasetOptions& options = result.options;
  DatasetConfig& config = options.config;
  bool step_given = false;
  using kt_common::cli::UsageError;
  kt_common::cli::ArgParser parser;
  const auto positiveInt = [&](const std::string& flag, int& target) {
    parser.option(flag, [flag, &target](const std::string& text) {
      const auto value = kt_common::parseInt(text);
      if (!value || *value < 1) throw UsageError(flag + ": '" + text + "' is not a positive integer");
      target = *value;
    });
  };
  positiveInt("--episodes", config.episodes);
  positiveInt("--steps", config.steps);
  positiveInt("--threads", config.threads);
  parser.option("--seed", [&](const std::string& text) {
    const auto value = kt_common::parseUnsigned(text);
    if (!value) throw UsageError("--seed: '" + text + "' is not a non-negative integer");
    config.seed = *value;
  });
  parser.option("--mode", [&](const std::string& text) {
    const auto mode = parseTensionMode(text);
    if (!mode) throw UsageError("--mode: '" + text + "' is not one of iid, walk, point_to_point, reversal, mixture");
    config.mode = *mode;
  });
  parser.option("--step", [&](const std::string& text) {
    const auto value = kt_common::parseFiniteDouble(text);
    if (!value || *value <= 0.0) throw UsageError("--step: '" + text + "' is not a positive number of newtons");
    config.shape.walk_step_min = config.shape.walk_step_max = *value;
    step_given = true;
  });
  parser.option("--step-range", [&](const std::string& text) {
    const std::size_t colon = text.find(':');
    const auto lo = kt_common::parseFiniteDouble(text.substr(0, colon));
    const auto hi = colon == std::string::npos ? std::nullopt : kt_common::parseFiniteDouble(text.substr(colon + 1));
    if (!lo || !hi || *lo <= 0.0 || *hi < *lo)
      throw UsageError("--step-range: '" + text + "' is not LO:HI newtons with 0 < LO <= HI");
    config.shape.walk_step_min = *lo;
    config.shape.walk_step_max = *hi;
    step_given = true;
  });
  parser.option("--out", [&](const std::string& text) {
    if (text.empty()) throw UsageError("--out needs a file name");
    options.out = text;
  });
  parser.flag("--force", options.force);
  parser.flag("--quiet", options.quiet);
  addModelFlags(parser, config.model);
  result.error = parser.parse(args, options.help);
  if (!result.error.empty()) return result;
  if (options.help) return result;
  if (step_given && config.mode != TensionMode::kWalk && config.mode != TensionMode::kMixture) {
    result.error = "--step and --step-range apply to --mode walk and mixture only";
  } else if (auto problem = validate(config)) {
    result.error = *problem;
  } else if (auto refused = kt_common::outputProblem(options.outputTarget())) {
    result.error = "--out: " + *refused;  // before hours of generation, not after
  }
  return result;
}

std::string datasetUsage(const std::string& program) {
  const DatasetOptions defaults;
  std::ostringstream out;
  out << "usage: " << program << " [options]\n"
      << "\n"
      << "Generates the forward-kinematics dataset of the paper (section III-B): episodes of steps, each starting at\n"
      << "rest (all tensions 0, recorded as step 0), tendon tensions drawn at every further step, the tip recorded.\n"
      << "Writes HDF5 (layout in docs/dataset_format.md) and prints the paper's Table I for the train split.\n"
      << "\n"
      << "options:\n"
      << "  --episodes N           number of episodes (default " << defaults.config.episodes << ")\n"
      << "  --steps N              steps per episode, the rest state included (default " << defaults.config.steps
      << ")\n"
      << "  --mode MODE            the tension protocol of the episodes (default iid):\n"
      << "                         iid (or uniform): every tension of every step independently uniform in\n"
      << "                           [0, max-tension], the paper's protocol;\n"
      << "                         walk: bounded random walk, Gaussian increments of an episode's standard deviation\n"
      << "                           (log-uniform in --step-range), reflected into [0, max-tension];\n"
      << "                         point_to_point: uniform set-points joined by minimum-jerk ramps of "
      << defaults.config.shape.ramp_steps_min << "-" << defaults.config.shape.ramp_steps_max << " steps,\n"
      << "                           each held for " << defaults.config.shape.dwell_steps_min << "-"
      << defaults.config.shape.dwell_steps_max << " steps;\n"
      << "                         reversal: cycles from rest, tendons ramped linearly up and back down, or an\n"
      << "                           antagonistic pair swapped;\n"
      << "                         mixture: each episode one of the four, " << 100.0 * kMixtureShare
      << " % each, drawn from the seed\n"
      << "  --step-range LO:HI     walk episodes: range of the increment standard deviation, N (default "
      << defaults.config.shape.walk_step_min << ":" << defaults.config.shape.walk_step_max
      << ", HI at most --max-tension)\n"
      << "  --step SIGMA           walk episodes: every episode SIGMA N (--step-range SIGMA:SIGMA)\n"
      << "  --seed S               random seed, non-negative integer (default " << defaults.config.seed
      << "); the data depend on the seed only, not on --threads\n"
      << "  --threads N            worker threads, each with its own solver (default " << defaults.config.threads
      << ", at most " << kMaxThreads << ")\n"
      << "                         episodes x steps is limited to " << kMaxDatasetSteps << "\n"
      << "  --out FILE             output HDF5 file (default " << defaults.out
      << "); an existing file is refused without --force\n"
      << kt_common::forceFlagHelp() << "  --quiet                no progress on stderr\n"
      << modelFlagsHelp() << "  --help                 print this help and exit\n"
      << "\n"
      << "Steps the solver does not solve are recorded with converged = 0 and counted in a warning.\n"
      << "exit status: 0 written, 1 usage error or the file could not be written.\n";
  return out.str();
}

std::string formatProgress(int done, int total, int steps_per_episode, double elapsed) {
  const double rate = elapsed > 0.0 ? done / elapsed : 0.0;
  char buffer[256];
  int used =
      std::snprintf(buffer, sizeof buffer, "%d/%d episodes (%.1f %%), %.1f episodes/s, %.0f steps/s, elapsed %.1f s",
                    done, total, total > 0 ? 100.0 * done / total : 100.0, rate, rate * steps_per_episode, elapsed);
  if (done < total && rate > 0.0 && used > 0 && used < static_cast<int>(sizeof buffer)) {
    std::snprintf(buffer + used, sizeof buffer - static_cast<std::size_t>(used), ", ETA %.0f s",
                  std::ceil((total - done) / rate));
  }
  return buffer;
}

}  // namespace cli
}  // namespace kt_cosserat_sim
