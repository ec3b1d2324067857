// kt_evaluate: the statistics of Tables II-III against a direct computation, the closed loop against IkRollout,
// skipped and limited episodes, the grouping by protocol, the tension smoothness, the simulator taken from the
// dataset (tendon friction included), the output names, the report and summary.csv, and the tool's outputs
// (Markdown, PNG, CSV) and errors.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "evaluation.hpp"
#include "ik_rollout.hpp"
#include "kt_common/testing/run_process.hpp"
#include "kt_cosserat_sim/dataset_hdf5.hpp"
#include "kt_inverse/default_model.hpp"
#include "kt_inverse/maneuver_experience.hpp"
#include "kt_inverse/random_weights.hpp"

using namespace kt_inverse;
using kt_cosserat_sim::cli::Dataset;
using kt_cosserat_sim::cli::ModelFlags;

namespace {

const std::string kDir = "/tmp/kt_test_evaluate_" + std::to_string(::getpid());

WeightsFile smallWeights(ModelKind kind, unsigned seed = 11) {
  GptConfig g;
  g.block_size = 5;
  g.n_layer = 1;
  g.n_head = 2;
  g.n_embd = 16;
  return randomWeights(kind, g, {}, seed);
}

// The real kt_dataset with `arguments`, quiet, writing `path` (in kDir).
kt_common::ProcessResult makeDataset(const std::string& path, const std::string& arguments) {
  return kt_common::runProcess(
      "mkdir -p '" + kDir + "' && '" + KT_DATASET_BINARY + "' " + arguments + " --quiet --out '" + path + "'", "");
}

// 10 episodes x 12 steps (2 test episodes), generated once by the real kt_dataset.
const Dataset& smallDataset() {
  static const Dataset d = [] {
    const auto r = makeDataset(kDir + "/d.h5", "--episodes 10 --steps 12 --seed 5");
    EXPECT_EQ(0, r.status) << r.err;
    return kt_cosserat_sim::cli::readDatasetHdf5(kDir + "/d.h5");
  }();
  return d;
}

// The lines of a CSV text after its header, each split at its commas (the tools' CSVs quote no field).
std::vector<std::vector<std::string>> csvRows(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string>& fields = rows.emplace_back();
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) fields.push_back(cell);
  }
  return rows;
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
  ASSERT_EQ(1u, r.protocols.size());
  EXPECT_EQ(TensionMode::kIid, r.tables().protocol);
  EXPECT_EQ(2, r.tables().episodes);
  EXPECT_EQ(22, r.tables().force.count);
  EXPECT_LT((r.tables().force.mean - mean).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((r.tables().force.std - var.cwiseSqrt()).cwiseAbs().maxCoeff(), 1e-9);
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
  std::vector<double> distances;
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
      distances.push_back((s.tip - d.tip(e, n + 1)).norm());
      ++count;
    }
  }
  EXPECT_EQ(k, r.steps.size());
  const PositionStats& p = r.tables().closed_loop.position;
  EXPECT_EQ(count, p.axes.count);
  EXPECT_LT((p.axes.mean - sum / count).cwiseAbs().maxCoeff(), 1e-12);
  // p95 by nearest rank, max and mean of the Euclidean distances.
  std::sort(distances.begin(), distances.end());
  EXPECT_EQ(distances.back(), p.max_distance);
  EXPECT_EQ(distances[static_cast<std::size_t>(0.95 * static_cast<double>(distances.size()))], p.p95_distance);
  double distance_sum = 0.0;
  for (double x : distances) distance_sum += x;
  EXPECT_NEAR(distance_sum / static_cast<double>(distances.size()), p.mean_distance, 1e-15);
  EXPECT_LE(p.mean_distance, p.p95_distance);
  EXPECT_EQ(11u, r.figure_desired.size() + static_cast<std::size_t>(p.failed_solves));  // the first test episode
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
  EXPECT_EQ(1, r.tables().episodes);
  EXPECT_EQ(1, r.tables().skipped_episodes);
  EvaluationOptions one;
  one.max_episodes = 1;
  std::vector<std::pair<int, int>> progress;
  one.progress = [&](int done, int total) { progress.emplace_back(done, total); };
  EXPECT_THROW(evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", d, ModelFlags{}, one),
               std::runtime_error);  // the only allowed episode is the skipped one
  EXPECT_EQ((std::vector<std::pair<int, int>>{{1, 1}}), progress);
}

namespace {

// The small dataset with one tip of its first test episode at x = `x` m (finite, so the dataset is valid; far
// beyond the range of any model's inputs); `first_test` is set to that episode.
Dataset withAFarTip(int& first_test, double x = 1e7) {
  Dataset d = smallDataset();
  first_test = 0;
  while (d.split[first_test] != 1) ++first_test;
  d.tip_position[3 * d.stepIndex(first_test, 5)] = x;
  return d;
}

}  // namespace

// A test episode with an input the model refuses (a tip 1e7 m away) is skipped whole, counted as refused and said
// why; the other episode is evaluated exactly as when it is the only test episode. Every variant, raw and refined.
TEST(Evaluation, AnEpisodeWithATipTheModelRefusesIsSkippedAndTheOthersEvaluatedAsWithoutIt) {
  int bad = 0;
  const Dataset d = withAFarTip(bad);
  Dataset without = d;
  without.split[bad] = 0;  // the same test split without the bad episode
  for (ModelKind kind : {ModelKind::kFfnn, ModelKind::kGptStream, ModelKind::kGptWindow}) {
    const std::string name = variantName(kind);
    const ModelEvaluation r = evaluateModel(makePredictor(smallWeights(kind), "m"), "m", d, ModelFlags{}, {});
    const ModelEvaluation ref = evaluateModel(makePredictor(smallWeights(kind), "m"), "m", without, ModelFlags{}, {});
    EXPECT_EQ(1, r.tables().episodes) << name;
    EXPECT_EQ(1, r.tables().refused_episodes) << name;
    EXPECT_EQ(0, r.tables().skipped_episodes) << name;
    ASSERT_EQ(1u, r.refusals.size()) << name;
    const std::string expected = "test episode " + std::to_string(bad) + " (iid): step 4 (teacher forced): model input";
    EXPECT_EQ(0u, r.refusals[0].find(expected)) << r.refusals[0];
    EXPECT_NE(std::string::npos, r.refusals[0].find("= 1e+07 is outside the range the model accepts")) << r.refusals[0];
    EXPECT_EQ(ref.tables().force.mean, r.tables().force.mean) << name;
    EXPECT_EQ(ref.tables().closed_loop.position.mean_distance, r.tables().closed_loop.position.mean_distance) << name;
    ASSERT_TRUE(r.tables().refined && ref.tables().refined) << name;
    EXPECT_EQ(ref.tables().refined->position.axes.mean, r.tables().refined->position.axes.mean) << name;
    ASSERT_EQ(ref.steps.size(), r.steps.size()) << name;
    for (std::size_t i = 0; i < r.steps.size(); ++i) EXPECT_EQ(ref.steps[i].applied, r.steps[i].applied) << name;
    EXPECT_NE(std::string::npos, formatSummaryCsv({r}).find(",iid,teacher_forced,refused_episodes,1,1\n"));
  }
  // As far as a double goes (inf as the model's float), the same; in a training episode it is not evaluated.
  const auto ffnn = [](const Dataset& data) {
    return evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", data, ModelFlags{}, {});
  };
  const ModelEvaluation farthest = ffnn(withAFarTip(bad, -1e300));
  EXPECT_EQ(1, farthest.tables().refused_episodes);
  EXPECT_EQ(ffnn(without).tables().force.mean, farthest.tables().force.mean);
  Dataset in_training = smallDataset();
  int training = 0;
  while (in_training.split[training] != 0) ++training;
  in_training.tip_position[3 * in_training.stepIndex(training, 5)] = 1e7;
  EXPECT_EQ(0, ffnn(in_training).tables().refused_episodes);
  EXPECT_EQ(2, ffnn(in_training).tables().episodes);
  // The only test episode refused: no usable episode, and the message says why.
  EvaluationOptions one;
  one.max_episodes = 1;
  try {
    evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", d, ModelFlags{}, one);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string::npos, std::string(e.what()).find("1 with an input the model refuses, the first: test "
                                                            "episode "))
        << e.what();
  }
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
  ASSERT_TRUE(r.refinement.has_value());
  ASSERT_TRUE(r.tables().refined.has_value());
  const ModelEvaluation::RefinementCost& c = *r.refinement;
  const LoopEvaluation& f = *r.tables().refined;
  EXPECT_EQ("min_tension", c.redundancy);
  // The test goals are tips of the same model: all reachable, reached within 0.01 mm (the tolerance: 1 um).
  EXPECT_EQ(0, f.unreachable);
  EXPECT_EQ(0, f.position.failed_solves);
  EXPECT_EQ(r.tables().closed_loop.position.axes.count, f.position.axes.count);
  EXPECT_LE(f.position.max_distance, RefinerOptions{}.tip_tolerance + 1e-8);
  EXPECT_LE(f.position.mean_distance, f.position.max_distance);
  EXPECT_LE(f.position.p95_distance, f.position.max_distance);
  EXPECT_GT(c.refine_us_median, 0.0);
  EXPECT_GE(c.refine_us_p99, c.refine_us_median);
  EXPECT_GT(c.solves_mean, 1.0);
  EXPECT_FALSE(c.experience.has_value());  // a frictionless limb makes no maneuvers
  // Tension statistics of both loops: the raw ones recomputed from the rollout CSV's applied tensions.
  double mean = 0.0, co = 0.0;
  for (const ModelEvaluation::Step& s : r.steps) {
    mean += s.applied.mean();
    co += std::min(s.applied(0), s.applied(2)) + std::min(s.applied(1), s.applied(3));
  }
  EXPECT_NEAR(mean / static_cast<double>(r.steps.size()), r.tables().closed_loop.tensions.mean, 1e-12);
  EXPECT_NEAR(co / static_cast<double>(r.steps.size()), r.tables().closed_loop.tensions.co_contraction, 1e-12);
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
  EXPECT_FALSE(without.refinement.has_value());
  EXPECT_FALSE(without.tables().refined.has_value());
  EXPECT_EQ(std::string::npos, formatEvaluationReport({without}, "d.h5").find("with refinement"));
}

// Goals 0.02 mm off the limb's tips (the test split's tips moved along one direction: some off the reachable set):
// within the default reach tolerance (0.05 mm) every one is reached, at its distance; with a reach tolerance of 1 um
// some are counted unreachable. The tolerance is in the report and in summary.csv.
TEST(Evaluation, GoalsWithinTheReachToleranceCountAsReachedAndTheirDistanceIsReported) {
  Dataset d = smallDataset();
  const Eigen::Vector3d offset = 2e-5 * Eigen::Vector3d(1, -1, 1).normalized();
  for (int e = 0; e < d.episodes; ++e)
    if (d.split[e] == 1)
      for (int n = 1; n < d.steps; ++n) Eigen::Vector3d::Map(&d.tip_position[3 * d.stepIndex(e, n)]) += offset;
  const auto evaluate = [&](double reach_tolerance) {
    EvaluationOptions o;
    o.refine->reach_tolerance = reach_tolerance;
    return evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", d, ModelFlags{}, o);
  };
  const ModelEvaluation tolerant = evaluate(RefinerOptions{}.reach_tolerance), strict = evaluate(1e-6);
  const LoopEvaluation &reached = *tolerant.tables().refined, &counted = *strict.tables().refined;
  EXPECT_EQ(0, reached.unreachable);
  EXPECT_GT(counted.unreachable, 0);
  EXPECT_GT(evaluate(1e-5).tables().refined->unreachable, 0);  // the former tolerance, 0.01 mm
  EXPECT_EQ(reached.position.axes.count, counted.position.axes.count);
  // The distances are reported either way: off the surface, beyond the refiner's 1 um, within the tolerance.
  EXPECT_GT(reached.position.max_distance, 1e-6);
  EXPECT_LE(reached.position.max_distance, RefinerOptions{}.reach_tolerance);
  EXPECT_EQ(5e-5, tolerant.refinement->reach_tolerance);
  EXPECT_EQ(1e-6, strict.refinement->reach_tolerance);
  EXPECT_NE(std::string::npos, formatEvaluationReport({strict}, "d.h5").find("reach tolerance of 0.0010 mm"));
  EXPECT_NE(std::string::npos, formatSummaryCsv({strict}).find(",all,refined,reach_tolerance,1e-06,m\n"));
}

// The small dataset with its 2 test episodes relabelled walk and reversal, and 2 train episodes relabelled too.
Dataset relabelled(const std::vector<TensionMode>& test_modes) {
  Dataset d = smallDataset();
  std::size_t k = 0;
  for (int e = 0; e < d.episodes; ++e) {
    if (d.split[e] == 1)
      d.mode[e] = static_cast<std::uint8_t>(test_modes.at(k++));
    else
      d.mode[e] = static_cast<std::uint8_t>(TensionMode::kPointToPoint);  // train episodes are never evaluated
  }
  return d;
}

TEST(Evaluation, GroupsTheTestEpisodesByTheirModeAndReportsEachProtocol) {
  const Dataset d = relabelled({TensionMode::kReversal, TensionMode::kWalk});
  const auto present = testProtocols(d);
  ASSERT_EQ(2u, present.size());
  EXPECT_EQ(TensionMode::kWalk, present[0].first);  // code order
  EXPECT_EQ(1, present[0].second);
  EXPECT_EQ(TensionMode::kReversal, present[1].first);
  EvaluationOptions options;
  options.refine.reset();
  std::vector<std::pair<int, int>> progress;
  options.progress = [&](int done, int total) { progress.emplace_back(done, total); };
  const ModelEvaluation r =
      evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", d, ModelFlags{}, options);
  EXPECT_EQ((std::vector<std::pair<int, int>>{{1, 2}, {2, 2}}), progress);
  options.progress = nullptr;
  ASSERT_EQ(2u, r.protocols.size());
  EXPECT_EQ(TensionMode::kWalk, r.protocols[0].protocol);
  EXPECT_EQ(TensionMode::kReversal, r.protocols[1].protocol);
  EXPECT_EQ(0u, r.tables_protocol);  // no iid: the first protocol
  // Each protocol holds exactly its episode: the force error of that episode alone, its 11 closed-loop steps.
  auto ffnn = makePredictor(smallWeights(ModelKind::kFfnn), "f");
  for (const ProtocolEvaluation& p : r.protocols) {
    EXPECT_EQ(1, p.episodes);
    int episode = -1;
    for (int e = 0; e < d.episodes; ++e)
      if (d.split[e] == 1 && d.mode[e] == static_cast<std::uint8_t>(p.protocol)) episode = e;
    ASSERT_GE(episode, 0);
    Eigen::Vector4d mean = Eigen::Vector4d::Zero();
    for (int n = 0; n + 1 < d.steps; ++n)
      mean +=
          (ffnn->predict(d.tip(episode, n), d.tension(episode, n), d.tip(episode, n + 1)) - d.tension(episode, n + 1))
              .cwiseAbs() /
          (d.steps - 1);
    EXPECT_LT((p.force.mean - mean).cwiseAbs().maxCoeff(), 1e-9) << toString(p.protocol);
    EXPECT_EQ(11, p.closed_loop.position.axes.count + p.closed_loop.position.failed_solves);
  }
  for (const ModelEvaluation::Step& s : r.steps) EXPECT_EQ(static_cast<std::uint8_t>(s.protocol), d.mode[s.episode]);
  // One protocol asked for: the same figures as that protocol's of the whole evaluation.
  options.protocols = {TensionMode::kReversal};
  const ModelEvaluation reversal =
      evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", d, ModelFlags{}, options);
  ASSERT_EQ(1u, reversal.protocols.size());
  EXPECT_EQ(r.protocols[1].force.mean, reversal.protocols[0].force.mean);
  EXPECT_EQ(r.protocols[1].closed_loop.position.axes.mean, reversal.protocols[0].closed_loop.position.axes.mean);
  EXPECT_EQ(11u, reversal.steps.size());

  const std::string report = formatEvaluationReport({r}, "d.h5");
  for (const char* text : {"Tables II-III and Fig. 5: the test episodes of protocol walk (the dataset has no iid",
                           "Force error per protocol", "| ffnn | walk | 1 | 0 |", "| ffnn | reversal | 1 | 0 |",
                           "Positioning error per protocol", "Tensions per protocol"})
    EXPECT_NE(std::string::npos, report.find(text)) << text << "\n" << report;
}

TEST(Evaluation, ParsesAndSelectsProtocolsAndRefusesUnknownOrAbsentOnes) {
  std::string error;
  const auto all = parseProtocols("all", error);
  ASSERT_TRUE(all.has_value());
  EXPECT_TRUE(all->empty());
  const auto two = parseProtocols("reversal,iid", error);
  ASSERT_TRUE(two.has_value());
  EXPECT_EQ((std::vector<TensionMode>{TensionMode::kReversal, TensionMode::kIid}), *two);
  for (const char* bad : {"mixture", "walks", "", "iid,", "iid,iid"}) {
    error.clear();
    EXPECT_FALSE(parseProtocols(bad, error).has_value()) << bad;
    EXPECT_FALSE(error.empty()) << bad;
  }
  parseProtocols("iid,walk,bogus", error);
  EXPECT_EQ(0u, error.find("unknown protocol 'bogus'")) << error;
  parseProtocols("walk,walk", error);
  EXPECT_EQ("protocol 'walk' given twice", error);

  const Dataset& d = smallDataset();  // iid only
  EXPECT_EQ(std::vector<TensionMode>{TensionMode::kIid}, selectProtocols(d, {}));
  try {
    selectProtocols(d, {TensionMode::kIid, TensionMode::kWalk});
    FAIL() << "walk is absent";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string("protocol walk: no test episode of the dataset has it (test episodes by protocol: iid 2)"),
              e.what());
  }
  Dataset no_test = d;
  no_test.split.assign(no_test.split.size(), 0);
  EXPECT_THROW(selectProtocols(no_test, {}), std::runtime_error);
  EvaluationOptions walk;
  walk.protocols = {TensionMode::kWalk};
  EXPECT_THROW(evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", d, ModelFlags{}, walk),
               std::runtime_error);
}

TEST(Evaluation, TensionSmoothnessIsTheMeanAndMaxChangePerStepOfTheAppliedAndOfTheDatasetsTensions) {
  // A known reference sequence: tendon 1 rises by 0.5 N a step from rest, tendon 3 alternates 0 / 2 N, the others
  // stay 0 (the teacher-forced figures only read the dataset's tensions; the closed loop reads the tips).
  Dataset d = smallDataset();
  for (int e = 0; e < d.episodes; ++e)
    for (int n = 0; n < d.steps; ++n) {
      Eigen::Map<Eigen::Vector4d> T(&d.tensions[4 * d.stepIndex(e, n)]);
      T << 0.5 * n, 0.0, n % 2 == 1 ? 2.0 : 0.0, 0.0;
    }
  EvaluationOptions options;
  options.refine.reset();
  const ModelEvaluation r =
      evaluateModel(makePredictor(smallWeights(ModelKind::kGptStream), "s"), "s", d, ModelFlags{}, options);
  const TensionStats& ref = r.tables().reference;
  EXPECT_EQ(22, ref.count);
  EXPECT_LT((ref.change_mean - Eigen::Vector4d(0.5, 0.0, 2.0, 0.0)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(Eigen::Vector4d(0.5, 0.0, 2.0, 0.0), ref.change_max);
  EXPECT_DOUBLE_EQ(0.625, ref.changeMean());
  EXPECT_EQ(2.0, ref.changeMax());
  // Steps 1..11: T1 = 0.5 n (mean 3), T3 = 2 on the 6 odd steps; mean tension (3 + 12 / 11) / 4.
  EXPECT_NEAR((3.0 + 12.0 / 11.0) / 4.0, ref.mean, 1e-12);

  // The closed loop's: recomputed from its applied tensions, each step against the one before (rest first).
  Eigen::Vector4d sum = Eigen::Vector4d::Zero(), max = Eigen::Vector4d::Zero(), previous = Eigen::Vector4d::Zero();
  long count = 0;
  for (const ModelEvaluation::Step& s : r.steps) {
    if (s.step == 0) previous.setZero();
    if (!s.solved) continue;
    const Eigen::Vector4d change = (s.applied - previous).cwiseAbs();
    sum += change;
    max = max.cwiseMax(change);
    previous = s.applied;
    ++count;
  }
  const TensionStats& loop = r.tables().closed_loop.tensions;
  ASSERT_EQ(count, loop.count);
  EXPECT_LT((loop.change_mean - sum / count).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(max, loop.change_max);
  EXPECT_GT(loop.changeMax(), 0.0);
}

TEST(Evaluation, SimulatesTheDatasetsLimbWithItsFrictionUnlessTheFlagsSayOtherwise) {
  const std::string path = kDir + "/mu.h5";
  const auto made = makeDataset(path, "--mode walk --episodes 10 --steps 12 --seed 3 --tendon-friction 0.2");
  ASSERT_EQ(0, made.status) << made.err;
  const Dataset d = kt_cosserat_sim::cli::readDatasetHdf5(path);
  const EvaluationSimulator own = resolveSimulator(d, path, ModelFlags{});
  EXPECT_EQ(0.2, own.flags.model().tendon_friction);
  EXPECT_TRUE(own.differences.empty()) << own.differences;
  EXPECT_NE(std::string::npos, own.description.find("the dataset's limb")) << own.description;
  EXPECT_NE(std::string::npos, own.description.find("tendon friction mu = 0.2")) << own.description;

  // A flag still wins, and the difference is said.
  ModelFlags frictionless;
  frictionless.tendon_friction = 0.0;
  const EvaluationSimulator off = resolveSimulator(d, path, frictionless);
  EXPECT_EQ(0.0, off.flags.model().tendon_friction);
  EXPECT_NE(std::string::npos, off.differences.find("tendon_friction: 0.2 (dataset) vs 0 (evaluated)"))
      << off.differences;
  EXPECT_NE(std::string::npos, off.description.find("with the model flags on top")) << off.description;
  EXPECT_NE(std::string::npos, off.description.find("It differs from the dataset's limb: ")) << off.description;

  // A file without its limb (format 1): the library's defaults, said.
  Dataset old = d;
  old.limb_yaml.clear();
  const EvaluationSimulator defaults = resolveSimulator(old, path, ModelFlags{});
  EXPECT_EQ(0.0, defaults.flags.model().tendon_friction);
  EXPECT_NE(std::string::npos, defaults.description.find("the dataset records no limb")) << defaults.description;

  // The closed loop runs with the friction: it is IkRollout's with the dataset's limb, and not the frictionless one.
  EvaluationOptions options;
  options.refine.reset();
  const ModelEvaluation with =
      evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", d, own.flags, options);
  const ModelEvaluation without =
      evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", d, off.flags, options);
  IkRollout rollout(makePredictor(smallWeights(ModelKind::kFfnn), "f"), own.flags);
  std::size_t k = 0;
  bool differs = false;
  for (int e = 0; e < d.episodes; ++e) {
    if (d.split[e] != 1) continue;
    rollout.reset();
    for (int n = 0; n + 1 < d.steps; ++n, ++k) {
      const RolloutStep s = rollout.step(d.tip(e, n + 1));
      ASSERT_LT(k, with.steps.size());
      EXPECT_LT((s.tip - with.steps[k].tip).norm(), 1e-12) << "episode " << e << " step " << n;
      differs = differs || (with.steps[k].tip - without.steps[k].tip).norm() > 1e-6;
    }
  }
  EXPECT_TRUE(differs) << "friction 0.2 and 0 gave the same closed loop";
}

// With tendon friction the refinement's planner starts as kt_ik's does: from the limb's shipped experience, from the
// maneuvers given (checked against the limb), or from an empty memory.
TEST(Evaluation, WithFrictionTheRefinementStartsFromTheShippedTheGivenOrNoExperience) {
  const std::string path = kDir + "/mu_experience.h5";
  const auto made = makeDataset(path, "--mode walk --episodes 10 --steps 12 --seed 3 --tendon-friction 0.2");
  ASSERT_EQ(0, made.status) << made.err;
  const Dataset d = kt_cosserat_sim::cli::readDatasetHdf5(path);
  const ModelFlags flags = resolveSimulator(d, path, ModelFlags{}).flags;
  ASSERT_EQ(0.2, flags.model().tendon_friction);
  const auto evaluate = [&](const EvaluationOptions& options) {
    return evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", d, flags, options);
  };
  const std::vector<std::string> files = shippedExperiencePaths();
  ASSERT_FALSE(files.empty());
  const std::vector<SolvedManeuver> shipped = readExperienceFile(files.front());

  const ModelEvaluation by_default = evaluate(EvaluationOptions{});
  ASSERT_TRUE(by_default.refinement && by_default.refinement->experience);
  EXPECT_EQ(shipped.size(), *by_default.refinement->experience);
  EXPECT_EQ(0u, by_default.refinement->experience_note.find("maneuver experience " + files.front() + ": "))
      << by_default.refinement->experience_note;
  EXPECT_EQ(0, by_default.tables().refined->unreachable);

  EvaluationOptions none;
  none.shipped_experience = false;
  const ModelEvaluation from_nothing = evaluate(none);
  EXPECT_EQ(0u, *from_nothing.refinement->experience);
  EXPECT_EQ("", from_nothing.refinement->experience_note);
  // The memory changes the cost, not whether the goals are reached.
  EXPECT_EQ(0, from_nothing.tables().refined->unreachable);
  EXPECT_LE(from_nothing.tables().refined->position.max_distance, RefinerOptions{}.tip_tolerance + 1e-8);

  EvaluationOptions given;
  given.experience.assign(shipped.begin(), shipped.begin() + 100);
  const ModelEvaluation from_given = evaluate(given);
  EXPECT_EQ(100u, *from_given.refinement->experience);
  EXPECT_EQ("100 given solved maneuvers", from_given.refinement->experience_note);
  EXPECT_NE(std::string::npos, formatEvaluationReport({from_given}, path, "")
                                   .find("the approach-maneuver planner started from 100 solved maneuvers"));

  // Maneuvers whose tips are not this limb's are refused, not learned.
  EvaluationOptions wrong = given;
  for (SolvedManeuver& m : wrong.experience) m.tip.x() += 1e-3;
  try {
    evaluate(wrong);
    ADD_FAILURE() << "another limb's maneuvers were learned";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(0u, std::string(e.what()).find("the maneuver experience is not of the evaluated limb: ")) << e.what();
  }
  // Without the refinement there is no planner, and nothing is learned.
  EvaluationOptions raw = wrong;
  raw.refine.reset();
  EXPECT_FALSE(evaluate(raw).refinement.has_value());
}

TEST(Evaluation, OutputNamesAreTheVariantUnlessSeveralModelsShareIt) {
  EXPECT_EQ((std::vector<std::string>{"window", "stream", "ffnn"}),
            outputNames({"window", "stream", "ffnn"}, {"a/x.ktw", "b/x.ktw", "c/x.ktw"}));
  EXPECT_EQ((std::vector<std::string>{"stream_kt_stream_mixture", "stream_kt_stream_mixture_mu02", "ffnn"}),
            outputNames({"stream", "stream", "ffnn"},
                        {"/m/kt_stream_mixture.ktw", "/m/kt_stream_mixture_mu02.ktw", "/m/ffnn.ktw"}));
  EXPECT_EQ((std::vector<std::string>{"stream_model_1", "stream_model_2", "stream_my_model_v2"}),
            outputNames({"stream", "stream", "stream"}, {"run1/model.ktw", "run2/model.ktw", "my model,v2.ktw"}));
  EXPECT_THROW(outputNames({"ffnn", "ffnn", "ffnn"}, {"a/m.ktw", "b/m.ktw", "m_1.ktw"}), std::runtime_error);
}

TEST(Evaluation, SummaryCsvHoldsEveryFigureInLongFormatInSiUnits) {
  const Dataset d = relabelled({TensionMode::kIid, TensionMode::kWalk});
  ModelEvaluation r = evaluateModel(makePredictor(smallWeights(ModelKind::kGptStream), "s"), "dir,1/s.ktw", d,
                                    ModelFlags{}, EvaluationOptions{});
  const std::string csv = formatSummaryCsv({r});
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ("model_file,variant,protocol,loop,metric,value,unit", line);
  std::map<std::string, std::string> values;  // "protocol,loop,metric" -> "value,unit"
  while (std::getline(lines, line)) {
    const std::string prefix = "\"dir,1/s.ktw\",stream,";  // quoted: the file name holds a comma
    ASSERT_EQ(0u, line.find(prefix)) << line;
    const std::string rest = line.substr(prefix.size());
    std::vector<std::string> f;
    std::stringstream fields(rest);
    for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
    ASSERT_EQ(5u, f.size()) << line;
    EXPECT_TRUE(values.emplace(f[0] + "," + f[1] + "," + f[2], f[3] + "," + f[4]).second) << "repeated: " << line;
  }
  const auto value = [&](const std::string& key) {
    const auto it = values.find(key);
    EXPECT_NE(values.end(), it) << key;
    return it == values.end() ? NAN : std::stod(it->second.substr(0, it->second.find(',')));
  };
  const auto unit = [&](const std::string& key) {
    const auto it = values.find(key);
    return it == values.end() ? std::string() : it->second.substr(it->second.find(',') + 1);
  };
  // The values are printed with 9 significant digits.
  const auto expectValue = [&](double expected, const std::string& key, const std::string& expected_unit) {
    EXPECT_NEAR(expected, value(key), 1e-8 * std::abs(expected)) << key;
    EXPECT_EQ(expected_unit, unit(key)) << key;
  };
  const ProtocolEvaluation& walk = r.protocols[1];
  ASSERT_EQ(TensionMode::kWalk, walk.protocol);
  expectValue(walk.force.mean(2), "walk,teacher_forced,force_mae_T3", "N");
  expectValue(walk.force_difference.std(1), "walk,teacher_forced,force_std_T2-T4", "N");
  expectValue(1.0, "walk,teacher_forced,episodes", "1");
  expectValue(walk.closed_loop.position.p95_distance, "walk,closed_loop,distance_p95", "m");  // m, not the report's mm
  expectValue(walk.closed_loop.position.axes.mean(1), "walk,closed_loop,position_mae_y", "m");
  expectValue(walk.refined->position.max_distance, "walk,refined,distance_max", "m");
  expectValue(walk.reference.changeMax(), "walk,teacher_forced,reference_dT_max", "N");
  expectValue(walk.closed_loop.tensions.changeMean(), "walk,closed_loop,dT_mean", "N");
  expectValue(walk.closed_loop.tensions.change_max(3), "walk,closed_loop,dT_max_T4", "N");
  expectValue(r.protocols[0].closed_loop.tensions.mean, "iid,closed_loop,tension_mean", "N");
  expectValue(0.0, "iid,refined,unreachable", "1");
  expectValue(1e-6 * r.predict_us_median, "all,teacher_forced,predict_time_median", "s");
  EXPECT_EQ(values.end(), values.find("iid,closed_loop,unreachable"));  // the raw loop does not refine
  // Every per-protocol row of one protocol has its twin in the other: the same metrics for each.
  int iid = 0, walks = 0;
  for (const auto& kv : values) {
    if (kv.first.rfind("iid,", 0) == 0) ++iid;
    if (kv.first.rfind("walk,", 0) == 0) ++walks;
  }
  EXPECT_EQ(iid, walks);
  EXPECT_GT(iid, 60);

  EvaluationOptions raw;
  raw.refine.reset();
  r = evaluateModel(makePredictor(smallWeights(ModelKind::kFfnn), "f"), "f", d, ModelFlags{}, raw);
  EXPECT_EQ(std::string::npos, formatSummaryCsv({r}).find(",refined,"));
}

// kt_evaluate on a dataset with a far tip in one test episode: a warning names the episode and the model's problem,
// the report counts it as refused, and the run ends normally (exit 0) with the other episode evaluated.
TEST(KtEvaluateBinary, AnEpisodeTheModelRefusesIsAWarningAndARefusedCount) {
  int bad = 0;
  const Dataset d = withAFarTip(bad);
  kt_common::OutputTarget target;
  target.path = kDir + "/far_tip.h5";
  target.force = true;
  kt_cosserat_sim::cli::writeDatasetHdf5(target, d, {});
  const std::string f = kDir + "/far_tip_ffnn.ktw";
  writeWeights(f, smallWeights(ModelKind::kFfnn));
  const auto run = kt_common::runProcess(
      std::string("'") + KT_EVALUATE_BINARY + "' --data '" + target.path + "' --model '" + f + "' --no-refine", "");
  EXPECT_EQ(0, run.status) << run.err;
  EXPECT_NE(std::string::npos,
            run.err.find("kt_evaluate: warning: " + f + ": skipped test episode " + std::to_string(bad) +
                         " (iid): step 4 (teacher forced): model input r_d.x = "
                         "1e+07 is outside the range"))
      << run.err;
  EXPECT_NE(std::string::npos, run.out.find("| ffnn | iid | 1 | 0 | 1 |")) << run.out;
  std::remove(target.path.c_str());
  std::remove(f.c_str());
}

TEST(KtEvaluateBinary, WritesTheReportFiguresAndRolloutsAndRejectsBadArguments) {
  smallDataset();
  const std::string bin = std::string("'") + KT_EVALUATE_BINARY + "'";
  const std::string w = kDir + "/w.ktw", f = kDir + "/f.ktw";
  writeWeights(w, smallWeights(ModelKind::kGptWindow));
  writeWeights(f, smallWeights(ModelKind::kFfnn));
  const auto run = kt_common::runProcess(bin + " --data '" + kDir + "/d.h5' --model '" + w + "' --model '" + f +
                                             "' --figure-episodes 2 --out-dir '" + kDir + "'",
                                         "");
  ASSERT_EQ(0, run.status) << run.err;
  EXPECT_NE(std::string::npos, run.out.find("| window |")) << run.out;
  EXPECT_NE(std::string::npos, run.out.find("| ffnn |")) << run.out;
  EXPECT_EQ(run.out, kt_common::readWholeFile(kDir + "/evaluation.md"));
  for (const char* v : {"window", "ffnn"}) {
    const std::string png = kt_common::readWholeFile(kDir + "/fig5_" + v + ".png");
    ASSERT_GT(png.size(), 8u) << v;
    EXPECT_EQ("\x89PNG\r\n\x1a\n", png.substr(0, 8));
    std::istringstream csv(kt_common::readWholeFile(kDir + "/rollout_" + v + ".csv"));
    std::string header;
    std::getline(csv, header);
    EXPECT_EQ(0u, header.find("episode,step,goal_x"));
    int rows = 0;
    for (std::string l; std::getline(csv, l);) ++rows;
    EXPECT_EQ(22, rows);
    // Fig. 5's points: the goal and tip of each solved step of the two figure episodes (the whole test split here),
    // as in the rollout, and their distance.
    const std::string points = kt_common::readWholeFile(kDir + "/fig5_" + v + ".csv");
    EXPECT_EQ(0u, points.find("goal_x,goal_y,goal_z,tip_x,tip_y,tip_z,error\n")) << points;
    std::vector<std::vector<std::string>> expected;
    for (const auto& step : csvRows(kt_common::readWholeFile(kDir + "/rollout_" + v + ".csv")))
      if (step.at(16) == "1") expected.emplace_back(step.begin() + 2, step.begin() + 8);
    const auto figure = csvRows(points);
    ASSERT_EQ(expected.size(), figure.size()) << v;
    ASSERT_GT(figure.size(), 0u);
    for (std::size_t i = 0; i < figure.size(); ++i) {
      ASSERT_EQ(7u, figure[i].size());
      EXPECT_EQ(expected[i], std::vector<std::string>(figure[i].begin(), figure[i].begin() + 6)) << i;
      const Eigen::Vector3d goal(std::stod(figure[i][0]), std::stod(figure[i][1]), std::stod(figure[i][2]));
      const Eigen::Vector3d tip(std::stod(figure[i][3]), std::stod(figure[i][4]), std::stod(figure[i][5]));
      EXPECT_NEAR((tip - goal).norm(), std::stod(figure[i][6]), 1e-8) << i;  // 9 digits each
    }
  }
  EXPECT_EQ(1, kt_common::runProcess(bin, "").status);
  const auto missing = kt_common::runProcess(bin + " --data /nonexistent.h5 --model '" + w + "'", "");
  EXPECT_EQ(1, missing.status);
  EXPECT_NE(std::string::npos, missing.err.find("/nonexistent.h5")) << missing.err;
  EXPECT_EQ(1, kt_common::runProcess(bin + " --data x.h5 --episodes -1", "").status);
  const auto bad_redundancy = kt_common::runProcess(bin + " --data x.h5 --redundancy most", "");
  EXPECT_EQ(1, bad_redundancy.status);
  EXPECT_NE(std::string::npos, bad_redundancy.err.find("--redundancy: redundancy 'most'")) << bad_redundancy.err;
  EXPECT_EQ(1, kt_common::runProcess(bin + " --data x.h5 --redundancy pretension=11", "").status);
  for (const char* bad : {"-1e-6", "nan", "0.01"}) {
    const auto bad_reach = kt_common::runProcess(bin + " --data x.h5 --reach-tolerance " + bad, "");
    EXPECT_EQ(1, bad_reach.status) << bad;
    EXPECT_NE(std::string::npos, bad_reach.err.find("kt_evaluate: --reach-tolerance: ")) << bad_reach.err;
  }
  const auto strict =
      kt_common::runProcess(bin + " --data '" + kDir + "/d.h5' --model '" + f + "' --reach-tolerance 1e-6", "");
  EXPECT_EQ(0, strict.status) << strict.err;
  EXPECT_NE(std::string::npos, strict.out.find("reach tolerance of 0.0010 mm")) << strict.out;
  EXPECT_NE(std::string::npos, run.out.find("| window + refinement |")) << run.out;
  const auto raw = kt_common::runProcess(bin + " --data '" + kDir + "/d.h5' --model '" + f + "' --no-refine", "");
  EXPECT_EQ(0, raw.status) << raw.err;
  EXPECT_EQ(std::string::npos, raw.out.find("refinement |")) << raw.out;
  EXPECT_EQ(std::string::npos, raw.err.find("another limb")) << raw.err;  // the dataset's own limb

  // --limb: the closed loop runs the file's limb; the dataset's limb (the defaults) differs, which is said.
  kt_common::runProcess("printf 'material:\\n  youngs_modulus: 87500.0\\n' > '" + kDir + "/stiff.yaml'", "");
  const std::string stiff_run = bin + " --data '" + kDir + "/d.h5' --model '" + f + "' --no-refine --limb '" + kDir;
  const auto stiff = kt_common::runProcess(stiff_run + "/stiff.yaml'", "");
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
  const auto bad_limb = kt_common::runProcess(stiff_run + "'", "");  // a folder
  EXPECT_EQ(1, bad_limb.status);
  EXPECT_NE(std::string::npos, bad_limb.err.find(kDir + ": is a directory, not a limb file")) << bad_limb.err;
  kt_common::runProcess("rm -rf '" + kDir + "'", "");
}

// --out-dir D once computed everything and then failed when D did not exist; existing files were overwritten;
// tensions of 1e300 N in a dataset gave a 63-digit Table II.
TEST(KtEvaluateBinary, CreatesTheFolderChecksTheFilesBeforeEvaluatingAndRefusesImplausibleData) {
  kt_common::runProcess("mkdir -p '" + kDir + "'", "");  // the file again: the test before removes kDir
  kt_cosserat_sim::cli::writeDatasetHdf5({kDir + "/d.h5", true, {}, false}, smallDataset(), {});
  const std::string bin = std::string("'") + KT_EVALUATE_BINARY + "'";
  const std::string f = kDir + "/f.ktw", out = kDir + "/new/eval";
  writeWeights(f, smallWeights(ModelKind::kFfnn));
  const std::string base = bin + " --data '" + kDir + "/d.h5' --model '" + f + "' --out-dir '" + out + "'";
  const auto created = kt_common::runProcess(base, "");
  ASSERT_EQ(0, created.status) << created.err;
  const std::string report = kt_common::readWholeFile(out + "/evaluation.md");
  EXPECT_EQ(created.out, report);

  std::ofstream(out + "/rollout_ffnn.csv") << "mine";
  const auto refused = kt_common::runProcess(base, "");
  EXPECT_EQ(1, refused.status);
  EXPECT_NE(std::string::npos, refused.err.find(out + "/evaluation.md exists (use --force to replace it)"))
      << refused.err;
  EXPECT_EQ(std::string::npos, refused.err.find(f + " ...")) << "refused before the evaluation: " << refused.err;
  EXPECT_EQ("mine", kt_common::readWholeFile(out + "/rollout_ffnn.csv"));

  const auto forced = kt_common::runProcess(base + " --force", "");
  EXPECT_EQ(0, forced.status) << forced.err;
  EXPECT_EQ(0u, kt_common::readWholeFile(out + "/rollout_ffnn.csv").find("episode,step"));

  ASSERT_EQ(0, ::unlink((out + "/fig5_ffnn.png").c_str()));
  ASSERT_EQ(0, ::mkfifo((out + "/fig5_ffnn.png").c_str(), 0644));
  const auto fifo = kt_common::runProcess(base + " --force", "");
  EXPECT_EQ(1, fifo.status);
  EXPECT_NE(std::string::npos, fifo.err.find("fig5_ffnn.png is a FIFO")) << fifo.err;

  Dataset huge = smallDataset();
  huge.tensions[4 * huge.stepIndex(1, 2)] = 1e300;
  kt_cosserat_sim::cli::writeDatasetHdf5({kDir + "/huge.h5", true, {}, false}, huge, {});
  const auto implausible = kt_common::runProcess(bin + " --data '" + kDir + "/huge.h5' --model '" + f + "'", "");
  EXPECT_EQ(1, implausible.status);
  EXPECT_NE(
      std::string::npos,
      implausible.err.find("huge.h5: episode 1 step 2: tension of tendon 1 is 1e+300 N, above the maximum of 10 N"))
      << implausible.err;
  EXPECT_EQ("", implausible.out);
  kt_common::runProcess("rm -rf '" + kDir + "'", "");
}

// Fig. 5 is drawn by a Python script: without matplotlib the figure is missing, which is said (exit 1), and the
// report and every CSV, the figure's points included, are written all the same.
TEST(KtEvaluateBinary, WithoutMatplotlibWritesTheReportAndTheFiguresPointsAndSaysSo) {
  const std::string fake = kDir + "/fake", out = kDir + "/no_matplotlib", f = kDir + "/f.ktw";
  kt_common::runProcess("mkdir -p '" + fake + "/matplotlib' && echo 'raise ImportError(\"not here\")' > '" + fake +
                            "/matplotlib/__init__.py'",
                        "");
  kt_cosserat_sim::cli::writeDatasetHdf5({kDir + "/d.h5", true, {}, false}, smallDataset(), {});
  writeWeights(f, smallWeights(ModelKind::kFfnn));
  const auto run = kt_common::runProcess("PYTHONPATH='" + fake + "':\"$PYTHONPATH\" '" + KT_EVALUATE_BINARY +
                                             "' --data '" + kDir + "/d.h5' --model '" + f + "' --out-dir '" + out + "'",
                                         "");
  EXPECT_EQ(1, run.status) << run.err;
  EXPECT_NE(std::string::npos, run.err.find("kt_plot_tip_scatter: cannot import matplotlib")) << run.err;
  EXPECT_NE(std::string::npos, run.err.find("kt_evaluate: " + out + "/fig5_ffnn.png not drawn: ")) << run.err;
  EXPECT_EQ(run.out, kt_common::readWholeFile(out + "/evaluation.md"));
  EXPECT_EQ(0u, kt_common::readWholeFile(out + "/summary.csv").find("model_file,variant"));
  EXPECT_EQ(0u, kt_common::readWholeFile(out + "/rollout_ffnn.csv").find("episode,step"));
  EXPECT_EQ(11u, csvRows(kt_common::readWholeFile(out + "/fig5_ffnn.csv")).size());  // the first test episode
  EXPECT_NE(0, ::access((out + "/fig5_ffnn.png").c_str(), F_OK));
  kt_common::runProcess("rm -rf '" + kDir + "'", "");
}

// Installed, kt_evaluate runs the figure script beside it (lib/kt_inverse/ holds both), not the source tree's; a
// script that fails is said with its status.
TEST(KtEvaluateBinary, RunsTheFigureScriptBesideItselfAsInAnInstallSpace) {
  const std::string bin = kDir + "/installed", out = kDir + "/installed_eval", f = kDir + "/f.ktw";
  kt_common::runProcess("mkdir -p '" + bin + "' && cp '" + std::string(KT_EVALUATE_BINARY) + "' '" + bin +
                            "/kt_evaluate' && printf '#!/bin/sh\\necho \"$@\" > \"$0.args\"\\nexit 3\\n' > '" + bin +
                            "/kt_plot_tip_scatter' && chmod +x '" + bin + "/kt_plot_tip_scatter'",
                        "");
  kt_cosserat_sim::cli::writeDatasetHdf5({kDir + "/d.h5", true, {}, false}, smallDataset(), {});
  writeWeights(f, smallWeights(ModelKind::kFfnn));
  const auto run = kt_common::runProcess(
      "'" + bin + "/kt_evaluate' --data '" + kDir + "/d.h5' --model '" + f + "' --no-refine --out-dir '" + out + "'",
      "");
  EXPECT_EQ(1, run.status) << run.err;
  EXPECT_NE(std::string::npos,
            run.err.find(out + "/fig5_ffnn.png not drawn: " + bin + "/kt_plot_tip_scatter exited with status 3"))
      << run.err;
  EXPECT_EQ("--title desired vs achieved tip, ffnn (1 test episode(s), iid) " + out + "/fig5_ffnn.csv " + out +
                "/fig5_ffnn.png\n",
            kt_common::readWholeFile(bin + "/kt_plot_tip_scatter.args"));
  EXPECT_EQ(run.out, kt_common::readWholeFile(out + "/evaluation.md"));
  kt_common::runProcess("rm -rf '" + kDir + "'", "");
}

// A mixture made with tendon friction, evaluated per protocol on its own limb, two KT-streams from two
// files in one run; refusals of an unknown and of an absent protocol.
TEST(KtEvaluateBinary, EvaluatesEachProtocolOnTheDatasetsFrictionAndTellsTwoModelsOfOneVariantApart) {
  const std::string bin = std::string("'") + KT_EVALUATE_BINARY + "'";
  const std::string data = kDir + "/mu.h5", a = kDir + "/a.ktw", b = kDir + "/b.ktw", out = kDir + "/eval";
  const auto made = makeDataset(data, "--mode mixture --episodes 20 --steps 10 --seed 4 --tendon-friction 0.2");
  ASSERT_EQ(0, made.status) << made.err;
  const auto present = testProtocols(kt_cosserat_sim::cli::readDatasetHdf5(data));
  ASSERT_GE(present.size(), 2u) << "the seed must give a test split of several protocols";
  writeWeights(a, smallWeights(ModelKind::kGptStream, 1));
  writeWeights(b, smallWeights(ModelKind::kGptStream, 2));
  const std::string base = bin + " --data '" + data + "' --model '" + a + "' --model '" + b + "' --no-refine";
  const auto run = kt_common::runProcess(base + " --out-dir '" + out + "'", "");
  ASSERT_EQ(0, run.status) << run.err;
  EXPECT_EQ(std::string::npos, run.err.find("another limb")) << run.err;
  EXPECT_NE(std::string::npos, run.out.find("Simulator of the closed loops: the dataset's limb (its limb_yaml), "
                                            "tendon friction mu = 0.2"))
      << run.out;
  const std::string summary = kt_common::readWholeFile(out + "/summary.csv");
  for (const char* name : {"stream_a", "stream_b"}) {
    EXPECT_EQ(0u, kt_common::readWholeFile(out + "/rollout_" + std::string(name) + ".csv").find("episode,step"));
    EXPECT_EQ("\x89PNG", kt_common::readWholeFile(out + "/fig5_" + std::string(name) + ".png").substr(0, 4));
    for (const auto& [mode, count] : present) {
      const std::string protocol = toString(mode);
      EXPECT_NE(std::string::npos,
                run.out.find("| " + std::string(name) + " | " + protocol + " | " + std::to_string(count) + " |"))
          << name << " " << protocol << "\n"
          << run.out;
      const std::string file = std::string(name) == "stream_a" ? a : b;
      EXPECT_NE(std::string::npos, summary.find(file + ",stream," + protocol + ",teacher_forced,episodes," +
                                                std::to_string(count) + ",1\n"))
          << file << " " << protocol;
    }
  }
  // The two models' rows differ (their weights do): they are not one model reported twice.
  const auto row = [&](const std::string& name) {
    const auto at = run.out.find("| " + name + " | ", run.out.find("Positioning error per protocol"));
    if (at == std::string::npos) return std::string();
    const std::size_t cells = at + name.size() + 2;  // after "| <name>"
    return run.out.substr(cells, run.out.find('\n', at) - cells);
  };
  ASSERT_FALSE(row("stream_a").empty());
  EXPECT_NE(row("stream_a"), row("stream_b"));

  // A flag against the dataset's friction wins, warned and reported.
  const auto frictionless = kt_common::runProcess(base + " --tendon-friction 0", "");
  EXPECT_EQ(0, frictionless.status) << frictionless.err;
  EXPECT_NE(std::string::npos, frictionless.err.find("tendon_friction: 0.2 (dataset) vs 0 (evaluated)"))
      << frictionless.err;
  EXPECT_NE(std::string::npos, frictionless.out.find("It differs from the dataset's limb: tendon_friction: 0.2"))
      << frictionless.out;

  // One protocol; an unknown one; one the dataset does not have.
  const std::string one = toString(present.back().first);
  const auto only = kt_common::runProcess(base + " --protocol " + one, "");
  EXPECT_EQ(0, only.status) << only.err;
  EXPECT_EQ(std::string::npos, only.out.find("| stream_a | " + std::string(toString(present.front().first)) + " |"))
      << only.out;
  const auto unknown = kt_common::runProcess(base + " --protocol iid,mixture", "");
  EXPECT_EQ(1, unknown.status);
  EXPECT_NE(std::string::npos, unknown.err.find("--protocol: unknown protocol 'mixture'")) << unknown.err;
  kt_cosserat_sim::cli::writeDatasetHdf5({kDir + "/iid.h5", true, {}, false}, smallDataset(), {});
  const auto absent =
      kt_common::runProcess(bin + " --data '" + kDir + "/iid.h5' --model '" + a + "' --protocol reversal", "");
  EXPECT_EQ(1, absent.status);
  EXPECT_NE(std::string::npos,
            absent.err.find("protocol reversal: no test episode of the dataset has it (test episodes by protocol: "
                            "iid 2)"))
      << absent.err;
  EXPECT_EQ("", absent.out);
  kt_common::runProcess("rm -rf '" + kDir + "'", "");
}

// The refinement of a friction dataset starts from the limb's shipped experience, named on stderr and in the report;
// --experience FILE and --no-experience choose otherwise, and what cannot be used is refused before any evaluation.
TEST(KtEvaluateBinary, AFrictionDatasetsRefinementStartsFromTheShippedExperienceUnlessToldOtherwise) {
  const std::string path = kDir + "/mu_refined.h5", file = kDir + "/experience.csv";
  const auto made = makeDataset(path, "--mode walk --episodes 10 --steps 12 --seed 3 --tendon-friction 0.2");
  ASSERT_EQ(0, made.status) << made.err;
  const std::vector<SolvedManeuver> shipped = readExperienceFile(shippedExperiencePaths().front());
  std::ofstream(file) << formatExperience({shipped.begin(), shipped.begin() + 50});
  const std::string base =
      std::string("'") + KT_EVALUATE_BINARY + "' --data '" + path + "' --episodes 1 --model ffnn_mixture_mu02";
  const std::string caption = "the approach-maneuver planner started from ";

  const auto run = kt_common::runProcess(base, "");
  ASSERT_EQ(0, run.status) << run.err;
  EXPECT_NE(std::string::npos, run.err.find("kt_evaluate: maneuver experience " + shippedExperiencePaths().front()))
      << run.err;
  EXPECT_NE(std::string::npos, run.out.find(caption + std::to_string(shipped.size()) + " solved maneuvers")) << run.out;
  const auto none = kt_common::runProcess(base + " --no-experience", "");
  ASSERT_EQ(0, none.status) << none.err;
  EXPECT_EQ(std::string::npos, none.err.find("maneuver experience")) << none.err;
  EXPECT_NE(std::string::npos, none.out.find(caption + "0 solved maneuvers")) << none.out;
  const auto given = kt_common::runProcess(base + " --experience '" + file + "'", "");
  ASSERT_EQ(0, given.status) << given.err;
  EXPECT_NE(std::string::npos, given.err.find("kt_evaluate: 50 given solved maneuvers")) << given.err;
  EXPECT_NE(std::string::npos, given.out.find(caption + "50 solved maneuvers")) << given.out;

  const auto refused = [&](const std::string& arguments, const std::string& message) {
    const auto r = kt_common::runProcess(base + " " + arguments, "");
    EXPECT_EQ(1, r.status) << arguments;
    EXPECT_NE(std::string::npos, r.err.find(message)) << arguments << "\n" << r.err;
    EXPECT_EQ("", r.out) << arguments;
  };
  refused("--experience '" + file + "' --no-experience", "--experience and --no-experience exclude each other");
  refused("--experience '" + file + "' --no-refine", "--experience needs the refinement (drop --no-refine)");
  refused("--experience '" + file + "' --tendon-friction 0", "--experience needs tendon friction");
  refused("--experience '" + kDir + "/absent.csv'", "--experience " + kDir + "/absent.csv");
  kt_common::runProcess("rm -rf '" + kDir + "'", "");
}

// Without --model, a dataset whose limb has tendon friction is evaluated with each variant's shipped model trained
// for it (defaultModelFor), each named on stderr; --model still wins.
TEST(KtEvaluateBinary, AFrictionDatasetRunsTheShippedModelsTrainedForItsFriction) {
  const std::string path = kDir + "/mu_default.h5";
  const auto made = makeDataset(path, "--mode walk --episodes 10 --steps 12 --seed 3 --tendon-friction 0.2");
  ASSERT_EQ(0, made.status) << made.err;
  const std::string base = std::string("'") + KT_EVALUATE_BINARY + "' --data '" + path + "' --episodes 1 --no-refine";
  const auto run = kt_common::runProcess(base, "");
  EXPECT_EQ(0, run.status) << run.err;
  for (const char* model : {"kt_window_mixture_mu02", "kt_stream_mixture_mu02", "ffnn_mixture_mu02"}) {
    EXPECT_NE(std::string::npos, run.err.find(std::string("kt_evaluate: model ") + model + " (")) << run.err;
    EXPECT_NE(std::string::npos, run.err.find(std::string(model) + ".ktw ...")) << run.err;  // the one evaluated
  }
  const auto given = kt_common::runProcess(base + " --model ffnn", "");
  EXPECT_EQ(0, given.status) << given.err;
  EXPECT_EQ(std::string::npos, given.err.find("mu02")) << given.err;
  kt_common::runProcess("rm -rf '" + kDir + "'", "");
}
