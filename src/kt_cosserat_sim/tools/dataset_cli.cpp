#include "dataset_cli.hpp"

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
  ArgCursor cursor(args);
  auto needValue = [&](const std::string& flag) -> std::optional<std::string> {
    auto value = cursor.value();
    if (!value) result.error = flag + " needs a value";
    return value;
  };
  auto positiveInt = [&](const std::string& flag, int& target) {
    const auto text = needValue(flag);
    if (!text) return false;
    const auto value = parseInt(*text);
    if (!value || *value < 1) {
      result.error = flag + ": '" + *text + "' is not a positive integer";
      return false;
    }
    target = *value;
    return true;
  };
  auto noValue = [&](const std::string& flag) {
    if (cursor.hasInlineValue()) result.error = flag + " takes no value";
    return !cursor.hasInlineValue();
  };
  while (!cursor.done()) {
    const std::string flag = cursor.next();
    if (flag == "--help" || flag == "-h") {
      options.help = true;
    } else if (flag == "--episodes") {
      if (!positiveInt(flag, config.episodes)) return result;
    } else if (flag == "--steps") {
      if (!positiveInt(flag, config.steps)) return result;
    } else if (flag == "--threads") {
      if (!positiveInt(flag, config.threads)) return result;
    } else if (flag == "--seed") {
      const auto text = needValue(flag);
      if (!text) return result;
      const auto value = parseUnsigned(*text);
      if (!value) {
        result.error = "--seed: '" + *text + "' is not a non-negative integer";
        return result;
      }
      config.seed = *value;
    } else if (flag == "--mode") {
      const auto text = needValue(flag);
      if (!text) return result;
      const auto mode = parseTensionMode(*text);
      if (!mode) {
        result.error = "--mode: '" + *text + "' is not one of iid, walk, point_to_point, reversal, mixture";
        return result;
      }
      config.mode = *mode;
    } else if (flag == "--step") {
      const auto text = needValue(flag);
      if (!text) return result;
      const auto value = parseFiniteDouble(*text);
      if (!value || *value <= 0.0) {
        result.error = "--step: '" + *text + "' is not a positive number of newtons";
        return result;
      }
      config.shape.walk_step_min = config.shape.walk_step_max = *value;
      step_given = true;
    } else if (flag == "--step-range") {
      const auto text = needValue(flag);
      if (!text) return result;
      const std::size_t colon = text->find(':');
      const auto lo = parseFiniteDouble(text->substr(0, colon));
      const auto hi = colon == std::string::npos ? std::nullopt : parseFiniteDouble(text->substr(colon + 1));
      if (!lo || !hi || *lo <= 0.0 || *hi < *lo) {
        result.error = "--step-range: '" + *text + "' is not LO:HI newtons with 0 < LO <= HI";
        return result;
      }
      config.shape.walk_step_min = *lo;
      config.shape.walk_step_max = *hi;
      step_given = true;
    } else if (flag == "--out") {
      const auto text = needValue(flag);
      if (!text) return result;
      if (text->empty()) {
        result.error = "--out needs a file name";
        return result;
      }
      options.out = *text;
    } else if (flag == "--force") {
      if (!noValue(flag)) return result;
      options.force = true;
    } else if (flag == "--quiet") {
      if (!noValue(flag)) return result;
      options.quiet = true;
    } else {
      const FlagResult parsed = parseModelFlag(flag, cursor, config.model, result.error);
      if (parsed == FlagResult::kError) return result;
      if (parsed == FlagResult::kNotAModelFlag) {
        result.error = (flag.rfind("-", 0) == 0 ? "unknown option '" : "unexpected argument '") + flag + "'";
        return result;
      }
    }
  }
  if (options.help) return result;
  if (step_given && config.mode != TensionMode::kWalk && config.mode != TensionMode::kMixture) {
    result.error = "--step and --step-range apply to --mode walk and mixture only";
  } else if (auto problem = validate(config)) {
    result.error = *problem;
  } else if (auto refused = outputProblem(options.outputTarget())) {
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
      << forceFlagHelp() << "  --quiet                no progress on stderr\n"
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
