// kt_evaluate: the statistics of Tables II-III against a direct computation, the closed loop against IkRollout,
// skipped and limited episodes, the report, and the tool's outputs (Markdown, PNG, CSV) and errors.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "dataset_hdf5.hpp"
#include "evaluation.hpp"
#include "ik_rollout.hpp"
#include "kt_inverse/random_weights.hpp"
#include "run_process.hpp"

using namespace kt_inverse;
using kt_cosserat_sim::cli::Dataset;
using kt_cosserat_sim::cli::ModelFlags;
using kt_cosserat_sim::cli::readWholeFile;
using kt_cosserat_sim::cli::runProcess;

namespace {

const std::string kDir = "/tmp/kt_test_evaluate_" + std::to_string(::getpid());

WeightsFile smallWeights(ModelKind kind) {
  GptConfig g;
  g.block_size = 5;
  g.n_layer = 1;
  g.n_head = 2;
  g.n_embd = 16;
  return randomWeights(kind, g, {}, 11);
}

// 10 episodes x 12 steps (2 test episodes), generated once by the real kt_dataset.
const Dataset& smallDataset() {
  static const Dataset d = [] {
    const auto r = runProcess("mkdir -p '" + kDir + "' && '" + KT_DATASET_BINARY +
                                  "' --episodes 10 --steps 12 --seed 5 --quiet --out '" + kDir + "/d.h5'",
                              "");
    EXPECT_EQ(0, r.status) << r.err;
    return kt_cosserat_sim::cli::readDatasetHdf5(kDir + "/d.h5");
  }();
  return d;
}

}  // namespace

TEST(Evaluation, TableTwoIsTheMeanAndStdOfTheAbsoluteForceErrorOnTheTestSplit) {
  const Dataset& d = smallDataset();
  ModelFlags flags;
  const ModelEvaluation r =
      evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", d, flags, EvaluationOptions{});
  auto ffnn = makePredictor(smallWeights(ModelKind::kFfnn), "f");
  std::vector<Eigen::Vector4d> errors;
  for (int e = 0; e < d.episodes; ++e)
    if (d.split[e] == 1)
      for (int n = 0; n + 1 < d.steps; ++n)
        errors.push_back(
            (ffnn->predict(d.tip(e, n), d.tension(e, n), d.tip(e, n + 1)) - d.tension(e, n + 1)).cwiseAbs());
  ASSERT_EQ(2 * 11u, errors.size());
  Eigen::Vector4d mean = Eigen::Vector4d::Zero(), var = Eigen::Vector4d::Zero();
  for (const auto& a : errors) mean += a / errors.size();
  for (const auto& a : errors) var += (a - mean).cwiseAbs2() / errors.size();
  EXPECT_EQ(2, r.episodes);
  EXPECT_EQ(22, r.force.count);
  EXPECT_LT((r.force.mean - mean).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((r.force.std - var.cwiseSqrt()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Evaluation, TableThreeIsTheClosedLoopFromTheRestState) {
  const Dataset& d = smallDataset();
  ModelFlags flags;
  const ModelEvaluation r =
      evaluateModel(makePredictor(smallWeights(ModelKind::kGptWindow), "w"), "w", d, flags, EvaluationOptions{});
  IkRollout rollout(makePredictor(smallWeights(ModelKind::kGptWindow), "w"), flags);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  long count = 0;
  std::size_t k = 0;
  for (int e = 0; e < d.episodes; ++e) {
    if (d.split[e] != 1) continue;
    rollout.reset();
    for (int n = 0; n + 1 < d.steps; ++n, ++k) {
      const RolloutStep s = rollout.step(d.tip(e, n + 1));
      ASSERT_LT(k, r.steps.size());
      EXPECT_EQ(s.tensions, r.steps[k].applied);
      EXPECT_LT((s.tip - r.steps[k].tip).norm(), 1e-12);
      if (!s.solved) continue;
      sum += (s.tip - d.tip(e, n + 1)).cwiseAbs();
      ++count;
    }
  }
  EXPECT_EQ(k, r.steps.size());
  EXPECT_EQ(count, r.position.count);
  EXPECT_LT((r.position.mean - sum / count).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(11u, r.figure_desired.size() + static_cast<std::size_t>(r.failed_solves));  // the first test episode
  EXPECT_GT(r.predict_us_mean, 0.0);
}

TEST(Evaluation, LimitsTheEpisodesAndSkipsUnsolvedOnes) {
  Dataset d = smallDataset();
  int first_test = 0;
  while (d.split[first_test] != 1) ++first_test;
  d.converged[d.stepIndex(first_test, 3)] = 0;
  EvaluationOptions all;
  const ModelEvaluation r =
      evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", d, ModelFlags{}, all);
  EXPECT_EQ(1, r.episodes);
  EXPECT_EQ(1, r.skipped_episodes);
  EvaluationOptions one;
  one.max_episodes = 1;
  EXPECT_THROW(evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", d, ModelFlags{}, one),
               std::runtime_error);  // the only allowed episode is the skipped one
}

TEST(Evaluation, TheReportHasBothTablesAndTheRuntimesBesideThePapers) {
  const ModelEvaluation r = evaluateModel(makePredictor(smallWeights(ModelKind::kGptStream), "s"), "s", smallDataset(),
                                          ModelFlags{}, EvaluationOptions{});
  const std::string report = formatEvaluationReport({r}, "d.h5");
  for (const char* text : {"Table II", "Table III", "| paper: KT | 3.5 ± 3.1", "| stream |", "Runtime", "5920"})
    EXPECT_NE(std::string::npos, report.find(text)) << text << "\n" << report;
}

TEST(Evaluation, RefinedRowsReachEveryTestGoalAndReportTimeAndTensions) {
  const Dataset& d = smallDataset();
  const ModelEvaluation r =
      evaluateModel(makePredictor(smallWeights(ModelKind::kGptStream), "s"), "s", d, ModelFlags{}, EvaluationOptions{});
  ASSERT_TRUE(r.refined.has_value());
  const ModelEvaluation::Refined& f = *r.refined;
  EXPECT_EQ("min_tension", f.redundancy);
  // The test goals are tips of the same model: all reachable, reached within 0.01 mm (the tolerance: 1 um).
  EXPECT_EQ(0, f.unreachable);
  EXPECT_EQ(0, f.failed_solves);
  EXPECT_EQ(r.position.count, f.position.count);
  EXPECT_LE(f.max_distance, RefinerOptions{}.tip_tolerance + 1e-8);
  EXPECT_LE(f.mean_distance, f.max_distance);
  EXPECT_GT(f.refine_us_median, 0.0);
  EXPECT_GE(f.refine_us_p99, f.refine_us_median);
  EXPECT_GT(f.solves_mean, 1.0);
  // Tension statistics of both loops: the raw ones recomputed from the rollout CSV's applied tensions.
  double mean = 0.0, co = 0.0;
  for (const ModelEvaluation::Step& s : r.steps) {
    mean += s.applied.mean();
    co += std::min(s.applied(0), s.applied(2)) + std::min(s.applied(1), s.applied(3));
  }
  EXPECT_NEAR(mean / static_cast<double>(r.steps.size()), r.tensions.mean, 1e-12);
  EXPECT_NEAR(co / static_cast<double>(r.steps.size()), r.tensions.co_contraction, 1e-12);
  EXPECT_GE(f.tensions.co_contraction, 0.0);
  // Least tension: below the mean of the tensions that made the goals (which reach them too).
  double own = 0.0;
  long goals = 0;
  for (int e = 0; e < d.episodes; ++e)
    if (d.split[e] == 1)
      for (int n = 1; n < d.steps; ++n, ++goals) own += d.tension(e, n).mean();
  EXPECT_LT(f.tensions.mean, own / static_cast<double>(goals));
  const std::string report = formatEvaluationReport({r}, "d.h5");
  for (const char* text : {"Table III with refinement", "| stream + refinement |", "min_tension", "co-contraction"})
    EXPECT_NE(std::string::npos, report.find(text)) << text << "\n" << report;

  EvaluationOptions raw;
  raw.refine.reset();
  const ModelEvaluation without =
      evaluateModel(makePredictor(smallWeights(ModelKind::kGptStream), "s"), "s", d, ModelFlags{}, raw);
  EXPECT_FALSE(without.refined.has_value());
  EXPECT_EQ(std::string::npos, formatEvaluationReport({without}, "d.h5").find("with refinement"));
}

TEST(KtEvaluateBinary, WritesTheReportFiguresAndRolloutsAndRejectsBadArguments) {
  smallDataset();
  const std::string bin = std::string("'") + KT_EVALUATE_BINARY + "'";
  const std::string w = kDir + "/w.ktw", f = kDir + "/f.ktw";
  writeWeights(w, smallWeights(ModelKind::kGptWindow));
  writeWeights(f, smallWeights(ModelKind::kFfnn));
  const auto run = runProcess(bin + " --data '" + kDir + "/d.h5' --model '" + w + "' --model '" + f +
                                  "' --figure-episodes 2 --out-dir '" + kDir + "'",
                              "");
  ASSERT_EQ(0, run.status) << run.err;
  EXPECT_NE(std::string::npos, run.out.find("| window |")) << run.out;
  EXPECT_NE(std::string::npos, run.out.find("| ffnn |")) << run.out;
  EXPECT_EQ(run.out, readWholeFile(kDir + "/evaluation.md"));
  for (const char* v : {"window", "ffnn"}) {
    const std::string png = readWholeFile(kDir + "/fig5_" + v + ".png");
    ASSERT_GT(png.size(), 8u) << v;
    EXPECT_EQ("\x89PNG\r\n\x1a\n", png.substr(0, 8));
    std::istringstream csv(readWholeFile(kDir + "/rollout_" + v + ".csv"));
    std::string header;
    std::getline(csv, header);
    EXPECT_EQ(0u, header.find("episode,step,goal_x"));
    int rows = 0;
    for (std::string l; std::getline(csv, l);) ++rows;
    EXPECT_EQ(22, rows);
  }
  EXPECT_EQ(1, runProcess(bin, "").status);
  const auto missing = runProcess(bin + " --data /nonexistent.h5 --model '" + w + "'", "");
  EXPECT_EQ(1, missing.status);
  EXPECT_NE(std::string::npos, missing.err.find("/nonexistent.h5")) << missing.err;
  EXPECT_EQ(1, runProcess(bin + " --data x.h5 --episodes -1", "").status);
  const auto bad_redundancy = runProcess(bin + " --data x.h5 --redundancy most", "");
  EXPECT_EQ(1, bad_redundancy.status);
  EXPECT_NE(std::string::npos, bad_redundancy.err.find("--redundancy: redundancy 'most'")) << bad_redundancy.err;
  EXPECT_EQ(1, runProcess(bin + " --data x.h5 --redundancy pretension=11", "").status);
  EXPECT_NE(std::string::npos, run.out.find("| window + refinement |")) << run.out;
  const auto raw = runProcess(bin + " --data '" + kDir + "/d.h5' --model '" + f + "' --no-refine", "");
  EXPECT_EQ(0, raw.status) << raw.err;
  EXPECT_EQ(std::string::npos, raw.out.find("refinement |")) << raw.out;
  EXPECT_EQ(std::string::npos, raw.err.find("another limb")) << raw.err;  // the dataset's own limb

  // --limb: the closed loop runs the file's limb; the dataset's limb (the defaults) differs, which is said.
  runProcess("printf 'material:\\n  youngs_modulus: 87500.0\\n' > '" + kDir + "/stiff.yaml'", "");
  const std::string stiff_run = bin + " --data '" + kDir + "/d.h5' --model '" + f + "' --no-refine --limb '" + kDir;
  const auto stiff = runProcess(stiff_run + "/stiff.yaml'", "");
  EXPECT_EQ(0, stiff.status) << stiff.err;
  EXPECT_NE(std::string::npos,
            stiff.err.find("was made with another limb than the one evaluated (--limb and the model flags):\n"
                           "material/youngs_modulus: 70000 (dataset) vs 87500 (evaluated), +25 %\n"))
      << stiff.err;
  // Table III's row (the closed loop through the simulator) changes with the limb.
  auto tableThreeRow = [](const std::string& out) {
    const auto row = out.find("| ffnn |", out.find("Table III"));
    return row == std::string::npos ? std::string() : out.substr(row, out.find('\n', row) - row);
  };
  ASSERT_FALSE(tableThreeRow(raw.out).empty()) << raw.out;
  EXPECT_NE(tableThreeRow(raw.out), tableThreeRow(stiff.out));
  const auto bad_limb = runProcess(stiff_run + "'", "");  // a folder
  EXPECT_EQ(1, bad_limb.status);
  EXPECT_NE(std::string::npos, bad_limb.err.find(kDir + ": is a directory, not a limb file")) << bad_limb.err;
  runProcess("rm -rf '" + kDir + "'", "");
}

// Issue 8: --out-dir D computed everything and then failed when D did not exist; existing files were overwritten;
// tensions of 1e300 N in a dataset gave a 63-digit Table II.
TEST(KtEvaluateBinary, CreatesTheFolderChecksTheFilesBeforeEvaluatingAndRefusesImplausibleData) {
  runProcess("mkdir -p '" + kDir + "'", "");  // the file again: the test before removes kDir
  kt_cosserat_sim::cli::writeDatasetHdf5({kDir + "/d.h5", true, {}, false}, smallDataset(), {});
  const std::string bin = std::string("'") + KT_EVALUATE_BINARY + "'";
  const std::string f = kDir + "/f.ktw", out = kDir + "/new/eval";
  writeWeights(f, smallWeights(ModelKind::kFfnn));
  const std::string base = bin + " --data '" + kDir + "/d.h5' --model '" + f + "' --out-dir '" + out + "'";
  const auto created = runProcess(base, "");
  ASSERT_EQ(0, created.status) << created.err;
  const std::string report = readWholeFile(out + "/evaluation.md");
  EXPECT_EQ(created.out, report);

  std::ofstream(out + "/rollout_ffnn.csv") << "mine";
  const auto refused = runProcess(base, "");
  EXPECT_EQ(1, refused.status);
  EXPECT_NE(std::string::npos, refused.err.find(out + "/evaluation.md exists (use --force to replace it)"))
      << refused.err;
  EXPECT_EQ(std::string::npos, refused.err.find(f + " ...")) << "refused before the evaluation: " << refused.err;
  EXPECT_EQ("mine", readWholeFile(out + "/rollout_ffnn.csv"));

  const auto forced = runProcess(base + " --force", "");
  EXPECT_EQ(0, forced.status) << forced.err;
  EXPECT_EQ(0u, readWholeFile(out + "/rollout_ffnn.csv").find("episode,step"));

  ASSERT_EQ(0, ::unlink((out + "/fig5_ffnn.png").c_str()));
  ASSERT_EQ(0, ::mkfifo((out + "/fig5_ffnn.png").c_str(), 0644));
  const auto fifo = runProcess(base + " --force", "");
  EXPECT_EQ(1, fifo.status);
  EXPECT_NE(std::string::npos, fifo.err.find("fig5_ffnn.png is a FIFO")) << fifo.err;

  Dataset huge = smallDataset();
  huge.tensions[4 * huge.stepIndex(1, 2)] = 1e300;
  kt_cosserat_sim::cli::writeDatasetHdf5({kDir + "/huge.h5", true, {}, false}, huge, {});
  const auto implausible = runProcess(bin + " --data '" + kDir + "/huge.h5' --model '" + f + "'", "");
  EXPECT_EQ(1, implausible.status);
  EXPECT_NE(
      std::string::npos,
      implausible.err.find("huge.h5: episode 1 step 2: tension of tendon 1 is 1e+300 N, above the maximum of 10 N"))
      << implausible.err;
  EXPECT_EQ("", implausible.out);
  runProcess("rm -rf '" + kDir + "'", "");
}
