// kt_evaluate: the paper's Tables II-III, the runtime comparison and Fig. 5 on the test split of a kt_dataset file.
//
//   kt_evaluate --data kt_dataset.h5 [--model FILE ...] [--episodes N] [--figure-episodes N] [--out-dir DIR]
//               [--force] [--no-refine] [--redundancy R]
//               [simulator flags, as given to kt_dataset]
//
// Without --model: the three shipped models (window, stream, ffnn). The report (Markdown) goes to stdout and, with
// --out-dir, to DIR/evaluation.md beside DIR/fig5_<variant>.png and DIR/rollout_<variant>.csv.
#include <algorithm>
#include <exception>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "dataset_hdf5.hpp"
#include "evaluation.hpp"
#include "kt_inverse/plot.hpp"

namespace {

namespace sim = kt_cosserat_sim::cli;
using namespace kt_inverse;

struct Options {
  std::string data, out_dir;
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
    "(desired vs achieved tips, without refinement).\n"
    "\n"
    "options:\n"
    "  --data FILE            kt_dataset HDF5 file (its test split is used; tensions outside [0, --max-tension]\n"
    "                         or non-finite values are refused)\n"
    "  --model FILE           a weights file (repeatable; default: the shipped window, stream and ffnn models)\n"
    "  --episodes N           use the first N test episodes (default: all)\n"
    "  --figure-episodes N    test episodes drawn in Fig. 5 (default 1)\n"
    "  --no-refine            skip the rows with refinement\n"
    "  --redundancy R         the refinement's min_tension (default), min_change or pretension[=N]\n"
    "  --out-dir DIR          also write DIR/evaluation.md, DIR/fig5_<variant>.png, DIR/rollout_<variant>.csv\n"
    "                         (DIR is created if missing; the files are checked before the evaluation starts,\n"
    "                         existing ones are refused without --force)\n";

int usageError(const std::string& message) {
  std::cerr << "kt_evaluate: " << message << "\nTry 'kt_evaluate --help'.\n";
  return 1;
}

int run(const Options& o) {
  const sim::Dataset data = sim::readDatasetHdf5(o.data);
  if (auto problem = sim::validateValues(data, o.flags.model().max_tension))
    throw std::runtime_error(o.data + ": " + *problem);
  // Evaluated in another limb than its data's, a model is measured against the wrong simulator: said, not refused
  // (a deliberate mismatch is an experiment of its own).
  if (!data.limb_yaml.empty()) {
    const auto differences = kt_cosserat_sim::compareLimbModels(
        kt_cosserat_sim::parseLimbYaml(data.limb_yaml, o.data).model, o.flags.model());
    if (!differences.empty()) {
      std::cerr << "kt_evaluate: warning: " << o.data
                << " was made with another limb than the one evaluated (--limb and the model flags):\n"
                << kt_cosserat_sim::describeDifferences(differences, "dataset", "evaluated");
    }
  }
  std::vector<std::string> models = o.models;
  if (models.empty())
    for (ModelKind k : {ModelKind::kGptWindow, ModelKind::kGptStream, ModelKind::kFfnn})
      models.push_back(shippedModelPath(k));
  std::vector<std::unique_ptr<TensionPredictor>> predictors;
  for (const std::string& path : models) predictors.push_back(loadPredictor(path));

  // Every output is checked before the evaluation, which takes minutes: a refused file must not throw that away.
  std::vector<std::string> inputs = models;
  inputs.push_back(o.data);
  const auto target = [&](const std::string& name) {
    return sim::OutputTarget{o.out_dir + "/" + name, o.force, inputs, true};
  };
  if (!o.out_dir.empty()) {
    std::vector<std::string> names = {"evaluation.md"};
    for (const auto& predictor : predictors) {
      const std::string variant = variantName(predictor->kind());
      for (const std::string& name : {"rollout_" + variant + ".csv", "fig5_" + variant + ".png"}) {
        if (std::find(names.begin(), names.end(), name) != names.end()) {
          throw std::runtime_error("--out-dir: two models of variant " + variant + " would write the same " + name);
        }
        names.push_back(name);
      }
    }
    for (const std::string& name : names) {
      if (auto problem = sim::outputProblem(target(name))) throw std::runtime_error("--out-dir: " + *problem);
    }
  }

  std::vector<ModelEvaluation> results;
  for (std::size_t i = 0; i < models.size(); ++i) {
    std::cerr << "kt_evaluate: " << models[i] << " ...\n";
    results.push_back(evaluateModel(std::move(predictors[i]), models[i], data, o.flags, o.evaluation));
  }
  const std::string report = formatEvaluationReport(results, o.data);
  std::cout << report << std::flush;
  if (o.out_dir.empty()) return 0;
  sim::writeOutputBytes(target("evaluation.md"), report);
  for (const ModelEvaluation& r : results) {
    writeRolloutCsv(target("rollout_" + r.variant + ".csv"), r);
    sim::writeOutputFile(target("fig5_" + r.variant + ".png"), [&](const std::string& temporary) {
      plot::writeTipScatterPng(temporary, r.figure_desired, r.figure_achieved,
                               "desired vs achieved tip, " + r.variant + " (" +
                                   std::to_string(o.evaluation.figure_episodes) + " test episode(s))");
    });
  }
  std::cerr << "kt_evaluate: wrote " << o.out_dir << "/evaluation.md, fig5_*.png, rollout_*.csv\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  bool help = false;
  RefinerOptions redundancy;  // --redundancy, applied to o.evaluation.refine unless --no-refine
  const std::string error =
      sim::parseToolArgs(std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc), o.flags, help,
                         [&](const std::string& flag, sim::ArgCursor& cursor, std::string& problem) {
                           if (flag == "--force") {
                             if (cursor.hasInlineValue()) {
                               problem = "--force takes no value";
                               return sim::FlagResult::kError;
                             }
                             o.force = true;
                             return sim::FlagResult::kParsed;
                           }
                           if (flag == "--no-refine") {
                             if (cursor.hasInlineValue()) {
                               problem = "--no-refine takes no value";
                               return sim::FlagResult::kError;
                             }
                             o.evaluation.refine.reset();
                             return sim::FlagResult::kParsed;
                           }
                           if (flag != "--data" && flag != "--model" && flag != "--out-dir" && flag != "--episodes" &&
                               flag != "--figure-episodes" && flag != "--redundancy")
                             return sim::FlagResult::kNotAModelFlag;
                           const std::optional<std::string> value = cursor.value();
                           if (!value || value->empty()) {
                             problem = flag + " needs a value";
                             return sim::FlagResult::kError;
                           }
                           if (flag == "--data") {
                             o.data = *value;
                           } else if (flag == "--model") {
                             o.models.push_back(*value);
                           } else if (flag == "--out-dir") {
                             o.out_dir = *value;
                           } else if (flag == "--redundancy") {
                             if (auto bad = parseRedundancy(*value, redundancy)) {
                               problem = "--redundancy: " + *bad;
                               return sim::FlagResult::kError;
                             }
                           } else {
                             const std::optional<int> n = sim::parseInt(*value);
                             if (!n || *n < 0) {
                               problem = flag + ": '" + *value + "' is not a non-negative integer";
                               return sim::FlagResult::kError;
                             }
                             (flag == "--episodes" ? o.evaluation.max_episodes : o.evaluation.figure_episodes) = *n;
                           }
                           return sim::FlagResult::kParsed;
                         });
  if (help) {
    std::cout << kUsage << sim::forceFlagHelp() << sim::modelFlagsHelp();
    return 0;
  }
  if (!error.empty()) return usageError(error);
  if (o.data.empty()) return usageError("--data is required");
  if (o.evaluation.refine) {
    *o.evaluation.refine = redundancy;
    if (auto problem = validate(redundancy, o.flags.model().max_tension))
      return usageError("--redundancy: " + *problem);
  }
  if (auto warning = o.flags.accuracyWarning()) std::cerr << "kt_evaluate: warning: " << *warning << '\n';
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "kt_evaluate: " << e.what() << '\n';
    return 1;
  }
}
