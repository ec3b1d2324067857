// kt_evaluate: the paper's Tables II-III, the runtime comparison and Fig. 5 on the test split of a kt_dataset file.
//
//   kt_evaluate --data kt_dataset.h5 [--model FILE ...] [--episodes N] [--figure-episodes N] [--out-dir DIR]
//               [simulator flags, as given to kt_dataset]
//
// Without --model: the three shipped models (window, stream, ffnn). The report (Markdown) goes to stdout and, with
// --out-dir, to DIR/evaluation.md beside DIR/fig5_<variant>.png and DIR/rollout_<variant>.csv.
#include <exception>
#include <fstream>
#include <iostream>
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
  EvaluationOptions evaluation;
  sim::ModelFlags flags;
};

const char* const kUsage =
    "usage: kt_evaluate --data DATASET.h5 [options]\n"
    "\n"
    "Evaluates trained models on the test split of a kt_dataset file as in the paper (section V): Table II (force\n"
    "error, the dataset's states given), Table III (positioning error, the predicted forces applied by the simulator\n"
    "in closed loop from the rest state), the time per prediction, and Fig. 5 (desired vs achieved tips).\n"
    "\n"
    "options:\n"
    "  --data FILE            kt_dataset HDF5 file (its test split is used)\n"
    "  --model FILE           a weights file (repeatable; default: the shipped window, stream and ffnn models)\n"
    "  --episodes N           use the first N test episodes (default: all)\n"
    "  --figure-episodes N    test episodes drawn in Fig. 5 (default 1)\n"
    "  --out-dir DIR          also write DIR/evaluation.md, DIR/fig5_<variant>.png, DIR/rollout_<variant>.csv\n";

int usageError(const std::string& message) {
  std::cerr << "kt_evaluate: " << message << "\nTry 'kt_evaluate --help'.\n";
  return 1;
}

int run(const Options& o) {
  const sim::Dataset data = sim::readDatasetHdf5(o.data);
  std::vector<std::string> models = o.models;
  if (models.empty())
    for (ModelKind k : {ModelKind::kGptWindow, ModelKind::kGptStream, ModelKind::kFfnn})
      models.push_back(shippedModelPath(k));
  std::vector<ModelEvaluation> results;
  for (const std::string& path : models) {
    std::cerr << "kt_evaluate: " << path << " ...\n";
    results.push_back(evaluateModel(loadPredictor(path), path, data, o.flags, o.evaluation));
  }
  const std::string report = formatEvaluationReport(results, o.data);
  std::cout << report << std::flush;
  if (o.out_dir.empty()) return 0;
  std::ofstream md(o.out_dir + "/evaluation.md");
  if (!(md << report).flush()) throw std::runtime_error(o.out_dir + "/evaluation.md: cannot write");
  for (const ModelEvaluation& r : results) {
    writeRolloutCsv(o.out_dir + "/rollout_" + r.variant + ".csv", r);
    plot::writeTipScatterPng(o.out_dir + "/fig5_" + r.variant + ".png", r.figure_desired, r.figure_achieved,
                             "desired vs achieved tip, " + r.variant + " (" +
                                 std::to_string(o.evaluation.figure_episodes) + " test episode(s))");
  }
  std::cerr << "kt_evaluate: wrote " << o.out_dir << "/evaluation.md, fig5_*.png, rollout_*.csv\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  bool help = false;
  const std::string error =
      sim::parseToolArgs(std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc), o.flags, help,
                         [&](const std::string& flag, sim::ArgCursor& cursor, std::string& problem) {
                           if (flag != "--data" && flag != "--model" && flag != "--out-dir" && flag != "--episodes" &&
                               flag != "--figure-episodes")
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
    std::cout << kUsage << sim::modelFlagsHelp();
    return 0;
  }
  if (!error.empty()) return usageError(error);
  if (o.data.empty()) return usageError("--data is required");
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::cerr << "kt_evaluate: " << e.what() << '\n';
    return 1;
  }
}
