// kt_evaluate: the paper's Tables II-III, the runtime comparison and Fig. 5 on the test split of a kt_dataset file,
// and the same figures per protocol (the episodes' /mode) with the tension smoothness.
//
//   kt_evaluate --data kt_dataset.h5 [--model NAME|FILE ...] [--protocol LIST|all] [--episodes N]
//               [--figure-episodes N] [--out-dir DIR] [--force] [--no-refine] [--redundancy R]
//               [--reach-tolerance M] [--experience FILE | --no-experience]
//               [simulator flags; default: the dataset's limb]
//
// Without --model: the three shipped models (window, stream, ffnn). The report (Markdown) goes to stdout and, with
// --out-dir, to DIR/evaluation.md beside DIR/summary.csv, DIR/rollout_<name>.csv and Fig. 5: its points
// DIR/fig5_<name>.csv, drawn into DIR/fig5_<name>.png by the package's scripts/kt_plot_tip_scatter (matplotlib).
#include <chrono>
#include <exception>
#include <functional>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "evaluation.hpp"
#include "figure_script.hpp"
#include "ik_cli.hpp"
#include "kt_cosserat_sim/dataset_hdf5.hpp"
#include "kt_inverse/default_model.hpp"
#include "kt_inverse/maneuver_experience.hpp"

namespace {

namespace sim = kt_cosserat_sim::cli;
using namespace kt_inverse;

struct Options {
  std::string data, out_dir, experience;
  std::vector<std::string> models;
  bool force = false;
  EvaluationOptions evaluation;
  sim::ModelFlags flags;
};

const char* const kUsage =
    "usage: kt_evaluate --data DATASET.h5 [options]\n"
    "\n"
    "Evaluates trained models on the test split of a kt_dataset file as in the paper (section V): Table II (force\n"
    "error, the dataset's states given), Table III (positioning error, the predicted forces applied by the simulator\n"
    "in closed loop from the rest state), the same closed loop with every step refined on the limb model\n"
    "(TipRefiner: docs/exact_ik.md) with its time per goal and the tensions, the time per prediction, and Fig. 5\n"
    "(desired vs achieved tips, without refinement); each per protocol, the test episodes grouped by their /mode,\n"
    "with the tension smoothness (mean and max |dT| per step) of the closed loops and of the dataset.\n"
    "\n"
    "The simulator of the closed loops is the dataset's limb (limb_yaml, tendon friction included) unless --limb\n"
    "gives another; the model flags apply on top. A limb other than the dataset's is warned about and reported.\n"
    "\n"
    "options:\n"
    "  --data FILE            kt_dataset HDF5 file (its test split is used; tensions outside [0, --max-tension]\n"
    "                         or non-finite values are refused; a test episode with a tip the model refuses,\n"
    "                         beyond the range of its inputs, is skipped with a warning and counted as refused)\n"
    "  --model NAME|FILE      a shipped model's name (kt_stream_mixture, ...: models/README.md) or a weights\n"
    "                         file (a '/' or the .ktw suffix); repeatable; default: the shipped kt_window,\n"
    "                         kt_stream and ffnn models (for a limb with tendon friction, each variant's\n"
    "                         shipped model trained for that friction, the nearest). A model is named by\n"
    "                         its variant, or <variant>_<file stem> where several share a variant\n"
    "  --protocol LIST|all    the protocols evaluated: a comma-separated list of iid, walk, point_to_point,\n"
    "                         reversal (each must have test episodes), or all (default: those of the test split)\n"
    "  --episodes N           use the first N test episodes of each protocol (default: all)\n"
    "  --figure-episodes N    test episodes drawn in Fig. 5 (default 1; of iid, else of the first protocol)\n"
    "  --no-refine            skip the rows with refinement\n"
    "  --redundancy R         the refinement's min_tension (default), min_change or pretension[=N]\n"
    "  --experience FILE      with tendon friction: the solved maneuvers the refinement's planner starts from\n"
    "                         (a file of kt_ik --save-experience, of the evaluated limb); default: the limb's\n"
    "                         shipped experience when there is one (models/README.md), named on stderr\n"
    "  --no-experience        with tendon friction: the planner starts without solved maneuvers\n"
    "  --reach-tolerance M    a refined goal whose nearest reachable tip is within M metres counts as reached\n"
    "                         (default 5e-05, the model's accuracy; in [0, 0.001]); farther, unreachable\n"
    "  --out-dir DIR          also write DIR/evaluation.md, DIR/summary.csv (every figure, long format, SI),\n"
    "                         DIR/fig5_<name>.csv and .png, DIR/rollout_<name>.csv\n"
    "                         (DIR is created if missing; the files are checked before the evaluation starts,\n"
    "                         existing ones are refused without --force)\n";

// Fig. 5 of `r` from its fig5_<name>.csv, by the script (matplotlib); false, said on stderr, when it is not drawn.
bool drawFigure(const Options& o, const ModelEvaluation& r) {
  const std::string title = "desired vs achieved tip, " + r.name + " (" + std::to_string(o.evaluation.figure_episodes) +
                            " test episode(s), " + sim::toString(r.tables().protocol) + ")";
  const std::string csv = o.out_dir + "/fig5_" + r.name + ".csv", png = o.out_dir + "/fig5_" + r.name + ".png";
  std::vector<std::string> arguments = {"--title", title, csv, png};
  if (o.force) arguments.insert(arguments.begin(), "--force");
  const std::string script = figureScriptPath("kt_plot_tip_scatter");
  const std::optional<std::string> problem = runFigureScript(script, arguments);
  if (!problem) {
    std::cerr << "kt_evaluate: wrote " << png << '\n';
    return true;
  }
  std::cerr << "kt_evaluate: " << png << " not drawn: " << *problem << "; its points are in " << csv
            << " (the report and the other files are written)\n";
  return false;
}

// Without --model, the shipped model of each variant for the evaluated limb (its tendon friction).
void addDefaultModels(std::vector<std::string>& models, const EvaluationSimulator& simulator) {
  for (ModelKind k : {ModelKind::kGptWindow, ModelKind::kGptStream, ModelKind::kFfnn}) {
    const DefaultModel chosen = defaultModelFor(simulator.flags.model(), k);
    if (!chosen.reason.empty()) std::cerr << "kt_evaluate: " << chosen.reason << "; --model chooses another\n";
    models.push_back(chosen.path);
  }
}

// Refuses implausible data; warns about an inaccurate simulator and one that is not the dataset's.
void checkData(const Options& o, const sim::Dataset& data, const EvaluationSimulator& simulator) {
  if (auto problem = sim::validateValues(data, simulator.flags.model().max_tension))
    throw std::runtime_error(o.data + ": " + *problem);
  if (auto warning = simulator.flags.accuracyWarning()) std::cerr << "kt_evaluate: warning: " << *warning << '\n';
  // Evaluated in another limb than its data's, a model is measured against the wrong simulator: said, not refused
  // (a deliberate mismatch is an experiment of its own).
  if (!simulator.differences.empty()) {
    std::cerr << "kt_evaluate: warning: " << o.data
              << " was made with another limb than the one evaluated (--limb and the model flags):\n"
              << simulator.differences;
  }
}

// A line every 30 s at most: the report comes only at the end.
std::function<void(int, int)> progressLines() {
  using Clock = std::chrono::steady_clock;
  return [last_progress = Clock::now()](int done, int total) mutable {
    if (Clock::now() - last_progress < std::chrono::seconds(30) && done < total) return;
    last_progress = Clock::now();
    std::cerr << "kt_evaluate:   " << done << " of " << total << " test episodes\n";
  };
}

// The files of --out-dir, the models and the dataset their inputs.
struct OutputFolder {
  const Options& o;
  std::vector<std::string> inputs;
  kt_common::OutputTarget target(const std::string& name) const {
    return kt_common::OutputTarget{o.out_dir + "/" + name, o.force, inputs, true};
  }
  // Every output is checked before the evaluation, which takes minutes: a refused file must not throw that away.
  void check(const std::vector<std::string>& names) const {
    std::vector<std::string> files = {"evaluation.md", "summary.csv"};
    for (const std::string& name : names) {
      files.push_back("rollout_" + name + ".csv");
      files.push_back("fig5_" + name + ".csv");
      files.push_back("fig5_" + name + ".png");
    }
    for (const std::string& file : files) {
      if (auto problem = kt_common::outputProblem(target(file))) throw std::runtime_error("--out-dir: " + *problem);
    }
  }
  // The report, the CSVs, then the figures; false when a figure is not drawn (said on stderr).
  bool write(const std::vector<ModelEvaluation>& results, const std::string& report) const {
    kt_common::writeOutputBytes(target("evaluation.md"), report);
    kt_common::writeOutputBytes(target("summary.csv"), formatSummaryCsv(results));
    for (const ModelEvaluation& r : results) {
      writeRolloutCsv(target("rollout_" + r.name + ".csv"), r);
      writeTipScatterCsv(target("fig5_" + r.name + ".csv"), r);
    }
    std::cerr << "kt_evaluate: wrote " << o.out_dir << "/evaluation.md, summary.csv, rollout_*.csv, fig5_*.csv\n";
    bool drawn = true;
    for (const ModelEvaluation& r : results) drawn = drawFigure(o, r) && drawn;
    return drawn;
  }
};

int run(const Options& o) {
  // Names resolved first: an unknown one is refused before the dataset is read.
  std::vector<std::string> models;
  for (const std::string& name_or_file : o.models) models.push_back(resolveModelPath(name_or_file));
  const sim::Dataset data = sim::readDatasetHdf5(o.data);
  const EvaluationSimulator simulator = resolveSimulator(data, o.data, o.flags);
  if (models.empty()) addDefaultModels(models, simulator);
  checkData(o, data, simulator);
  EvaluationOptions evaluation = o.evaluation;
  if (!o.experience.empty()) {
    if (simulator.flags.model().tendon_friction == 0.0)
      throw std::runtime_error(
          "--experience needs tendon friction (the evaluated limb has none): a frictionless "
          "limb makes no maneuvers");
    try {
      evaluation.experience = readExperienceFile(o.experience);
    } catch (const ExperienceError& e) {
      throw std::runtime_error(std::string("--experience ") + e.what());
    }
    evaluation.shipped_experience = false;  // an empty file: an empty memory
  }
  evaluation.protocols = selectProtocols(data, evaluation.protocols);
  evaluation.progress = progressLines();
  std::vector<std::unique_ptr<TensionPredictor>> predictors;
  std::vector<std::string> variants;
  for (const std::string& path : models) {
    predictors.push_back(loadPredictor(path));
    variants.push_back(variantName(predictors.back()->kind()));
  }
  const std::vector<std::string> names = outputNames(variants, models);
  OutputFolder out{o, models};
  out.inputs.push_back(o.data);
  if (!o.experience.empty()) out.inputs.push_back(o.experience);
  if (!o.out_dir.empty()) out.check(names);

  std::vector<ModelEvaluation> results;
  for (std::size_t i = 0; i < models.size(); ++i) {
    std::cerr << "kt_evaluate: " << models[i] << " ...\n";
    results.push_back(evaluateModel(std::move(predictors[i]), models[i], data, simulator.flags, evaluation));
    results.back().name = names[i];
    if (results.back().refinement && !results.back().refinement->experience_note.empty())
      std::cerr << "kt_evaluate: " << results.back().refinement->experience_note << '\n';
    for (const std::string& refusal : results.back().refusals)
      std::cerr << "kt_evaluate: warning: " << models[i] << ": skipped " << refusal << '\n';
  }
  const std::string report = formatEvaluationReport(results, o.data, simulator.description);
  std::cout << report << std::flush;
  if (o.out_dir.empty()) return 0;
  return out.write(results, report) ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  bool help = false;
  RefinerOptions redundancy;  // --redundancy and --reach-tolerance, applied to o.evaluation.refine unless --no-refine
  const std::string error = sim::parseToolArgs(
      std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc), o.flags, help,
      [&](kt_common::cli::ArgParser& parser) {
        using kt_common::cli::nonEmpty;
        using kt_common::cli::UsageError;
        parser.flag("--force", o.force);
        parser.flag("--no-refine", [&o] { o.evaluation.refine.reset(); });
        parser.flag("--no-experience", [&o] { o.evaluation.shipped_experience = false; });
        parser.option("--experience",
                      nonEmpty("--experience", [&o](const std::string& value) { o.experience = value; }));
        parser.option("--data", nonEmpty("--data", [&o](const std::string& value) { o.data = value; }));
        parser.option("--model", nonEmpty("--model", [&o](const std::string& value) { o.models.push_back(value); }));
        parser.option("--out-dir", nonEmpty("--out-dir", [&o](const std::string& value) { o.out_dir = value; }));
        parser.option("--protocol", nonEmpty("--protocol", [&o](const std::string& value) {
                        std::string problem;
                        const auto protocols = parseProtocols(value, problem);
                        if (!protocols) throw UsageError("--protocol: " + problem);
                        o.evaluation.protocols = *protocols;
                      }));
        parser.option("--reach-tolerance", nonEmpty("--reach-tolerance", [&redundancy](const std::string& value) {
                        if (auto bad = cli::parseReachTolerance(value, redundancy))
                          throw UsageError("--reach-tolerance: " + *bad);
                      }));
        parser.option("--redundancy", nonEmpty("--redundancy", [&redundancy](const std::string& value) {
                        if (auto bad = parseRedundancy(value, redundancy)) throw UsageError("--redundancy: " + *bad);
                      }));
        const auto count = [&parser](const std::string& flag, int& target) {
          parser.option(flag, nonEmpty(flag, [flag, &target](const std::string& value) {
                          const std::optional<int> n = kt_common::parseInt(value);
                          if (!n || *n < 0) throw UsageError(flag + ": '" + value + "' is not a non-negative integer");
                          target = *n;
                        }));
        };
        count("--episodes", o.evaluation.max_episodes);
        count("--figure-episodes", o.evaluation.figure_episodes);
      });
  if (help) {
    std::cout << kUsage << kt_common::forceFlagHelp() << sim::modelFlagsHelp();
    return 0;
  }
  if (!error.empty()) return kt_common::cli::usageError(std::cerr, "kt_evaluate", error);
  if (o.data.empty()) return kt_common::cli::usageError(std::cerr, "kt_evaluate", "--data is required");
  if (!o.experience.empty() && !o.evaluation.shipped_experience)
    return kt_common::cli::usageError(std::cerr, "kt_evaluate", "--experience and --no-experience exclude each other");
  if (!o.experience.empty() && !o.evaluation.refine)
    return kt_common::cli::usageError(std::cerr, "kt_evaluate", "--experience needs the refinement (drop --no-refine)");
  if (o.evaluation.refine) {
    *o.evaluation.refine = redundancy;
    if (auto problem = validate(redundancy, o.flags.model().max_tension))
      return kt_common::cli::usageError(std::cerr, "kt_evaluate", "--redundancy: " + *problem);
  }
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "kt_evaluate: " << e.what() << '\n';
    return 1;
  }
}
