// kt_ik's contract (tools/ik_cli.hpp): goal lines in, "T1 T2 T3 T4 x y z" out, "line N:" errors and exit 2; the
// closed loop carries the applied tensions and the achieved tip into the next step; the process with --model,
// --variant and simulator flags; the shipped models load and run, an install space's from its share/ folder.
// Refinement: the flags, refined tips on the goal, unreachable goals answered with their nearest reachable tip (stderr
// line, exit 3), --nearest.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "friction_goals.hpp"
#include "ik_cli.hpp"
#include "kt_common/testing/run_process.hpp"
#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_inverse/default_model.hpp"
#include "kt_inverse/maneuver_experience.hpp"
#include "kt_inverse/random_weights.hpp"
#include "kt_inverse/tension_predictor.hpp"

using namespace kt_inverse;
using kt_cosserat_sim::cli::ModelFlags;

namespace {

GptConfig smallGpt() {
  GptConfig c;
  c.block_size = 4;
  c.n_layer = 2;
  c.n_head = 2;
  c.n_embd = 16;
  return c;
}

WeightsFile smallWeights(ModelKind kind, uint32_t seed = 3) { return randomWeights(kind, smallGpt(), {}, seed); }

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<double> numbers(const std::string& line) {
  std::istringstream in(line);
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

std::string writeWeightsFile(ModelKind kind) {
  const std::string path = "/tmp/test_kt_ik_" + std::to_string(::getpid()) + "_" + variantName(kind) + ".ktw";
  writeWeights(path, smallWeights(kind));
  return path;
}

// Tips the simulator reaches (kt_forward, default flags) with tensions 3 9 1 4, 6 2 5 1 and 1 1 8 3 N.
const std::string kGoals = "0.212509 0.070823 0.177035\n0.540994 0.123904 0.123913\n0.197081 -0.181597 -0.051888\n";

}  // namespace

TEST(GoalLine, ParsesThreeFiniteNumbersAndSkipsBlankAndCommentLines) {
  cli::GoalLine g = cli::parseGoalLine("0.5 -0.1\t2e-2\r");
  ASSERT_EQ(cli::GoalLine::Kind::kGoal, g.kind);
  EXPECT_EQ(Eigen::Vector3d(0.5, -0.1, 0.02), g.goal);
  EXPECT_EQ(cli::GoalLine::Kind::kSkip, cli::parseGoalLine("   ").kind);
  EXPECT_EQ(cli::GoalLine::Kind::kSkip, cli::parseGoalLine("# a comment").kind);
  EXPECT_EQ(cli::GoalLine::Kind::kGoal, cli::parseGoalLine("0.5 0 0  # trailing comment").kind);
}

TEST(GoalLine, NamesTheProblemOfABadLine) {
  EXPECT_EQ("expected a goal \"x y z\" (m), got 2 fields", cli::parseGoalLine("0.5 0.1").problem);
  EXPECT_EQ("expected a goal \"x y z\" (m), got 4 fields", cli::parseGoalLine("1 2 3 4").problem);
  EXPECT_EQ("y ('nan') is not a finite number", cli::parseGoalLine("0.5 nan 0").problem);
  EXPECT_EQ("z ('inf') is not a finite number", cli::parseGoalLine("0.5 0 inf").problem);
  EXPECT_EQ("x ('0.5m') is not a finite number", cli::parseGoalLine("0.5m 0 0").problem);
  EXPECT_EQ("x ('1e400') is not a finite number", cli::parseGoalLine("1e400 0 0").problem);
}

// The number rule shared with kt_forward (model_flags.hpp): a subnormal is the finite value it is (kt_ik rejected
// 1e-320 as "not a finite number" while kt_forward accepted it).
TEST(GoalLine, AcceptsSubnormalsLikeKtForward) {
  const cli::GoalLine g = cli::parseGoalLine("0.5 1e-320 -1e-320");
  ASSERT_EQ(cli::GoalLine::Kind::kGoal, g.kind) << g.problem;
  EXPECT_EQ(1e-320, g.goal.y());
  EXPECT_EQ(-1e-320, g.goal.z());
  EXPECT_EQ(0.0, cli::parseGoalLine("0.5 1e-400 0").goal.y());
}

struct IkRun {
  int status;
  std::vector<std::string> out, err;
};

IkRun runIkOn(IkRollout& rollout, const std::string& input) {
  std::istringstream in(input);
  std::ostringstream out, err;
  const int status = cli::runIk(rollout, in, out, err);
  return {status, lines(out.str()), lines(err.str())};
}

TEST(RunIk, PrintsTheAppliedTensionsAndTheTipTheSimulatorReachesWithThem) {
  ModelFlags flags;
  for (ModelKind kind : {ModelKind::kGptWindow, ModelKind::kGptStream, ModelKind::kFfnn}) {
    IkRollout rollout(makePredictor(smallWeights(kind), variantName(kind)), flags);
    const IkRun run = runIkOn(rollout, kGoals);
    ASSERT_EQ(0, run.status) << variantName(kind);
    ASSERT_EQ(3u, run.out.size());
    EXPECT_TRUE(run.err.empty());

    // Replay: an independent predictor of the same weights, fed the printed state, and a fresh simulator.
    auto reference = makePredictor(smallWeights(kind), "reference");
    auto solver = kt_cosserat_sim::makeForwardSolver(flags.model(), flags.solverOptions());
    Eigen::Vector3d tip = solver->solve(kt_cosserat_sim::Tensions::Zero()).tipPosition();
    Eigen::Vector4d T = Eigen::Vector4d::Zero();
    const std::vector<std::string> goals = lines(kGoals);
    for (std::size_t i = 0; i < goals.size(); ++i) {
      const std::vector<double> v = numbers(run.out[i]);
      ASSERT_EQ(7u, v.size()) << run.out[i];
      const Eigen::Vector4d printed(v[0], v[1], v[2], v[3]);
      const Eigen::Vector3d goal(numbers(goals[i]).data());
      const Eigen::Vector4d expected = clampTensions(reference->predict(tip, T, goal), flags.model().max_tension);
      EXPECT_LT((printed - expected).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + expected.cwiseAbs().maxCoeff()))
          << variantName(kind) << " step " << i;
      EXPECT_GE(printed.minCoeff(), 0.0);
      EXPECT_LE(printed.maxCoeff(), flags.model().max_tension);
      const kt_cosserat_sim::RodSolution rod = solver->solve(printed);
      ASSERT_TRUE(rod.converged);
      EXPECT_LT((rod.tipPosition() - Eigen::Vector3d(v[4], v[5], v[6])).norm(), 1e-7) << variantName(kind);
      tip = Eigen::Vector3d(v[4], v[5], v[6]);
      T = printed;
    }
  }
}

TEST(RunIk, ReportsBadLinesWithTheirNumberAndGoesOn) {
  IkRollout rollout(makePredictor(smallWeights(ModelKind::kGptStream), "stream"), ModelFlags{});
  const IkRun run = runIkOn(rollout, "0.55 0.05 0.02\n\n# comment\n0.5 0.1\n0.5 nan 0\n0 0 0.9\n0.5 -0.1 0.1\n");
  EXPECT_EQ(2, run.status);
  EXPECT_EQ(2u, run.out.size());
  ASSERT_EQ(3u, run.err.size());
  EXPECT_EQ("line 4: expected a goal \"x y z\" (m), got 2 fields", run.err[0]);
  EXPECT_EQ("line 5: y ('nan') is not a finite number", run.err[1]);
  EXPECT_EQ("line 6: goal out of reach: 0.9 m from the base, the limb is 0.6 m long", run.err[2]);
}

TEST(RunIk, ABadLineLeavesTheStateAsItWas) {
  ModelFlags flags;
  IkRollout a(makePredictor(smallWeights(ModelKind::kGptWindow), "a"), flags);
  IkRollout b(makePredictor(smallWeights(ModelKind::kGptWindow), "b"), flags);
  const IkRun clean = runIkOn(a, kGoals);
  const IkRun noisy = runIkOn(
      b, "0.212509 0.070823 0.177035\n1 2 3 4\n0.540994 0.123904 0.123913\n0.7 0 0\n0.197081 -0.181597 -0.051888\n");
  EXPECT_EQ(clean.out, noisy.out);
  EXPECT_EQ(2, noisy.status);
}

// A goal the model refuses (1e7 m: beyond the range of its inputs) is a "line N:" skip, not the end of the run: every
// variant, refined or with --nearest, with and without tendon friction, answers the lines after it exactly as the
// same input without it (the model's history, the tip, the tensions and the friction state are left as they were).
TEST(RunIk, AGoalTheModelRefusesIsSkippedAndTheLinesAfterItAreAnsweredAsWithoutIt) {
  struct Case {
    ModelKind kind;
    bool nearest;
    double friction;
  };
  const Case cases[] = {{ModelKind::kGptWindow, false, 0.0}, {ModelKind::kGptStream, false, 0.0},
                        {ModelKind::kFfnn, false, 0.0},      {ModelKind::kGptStream, true, 0.0},
                        {ModelKind::kFfnn, true, 0.0},       {ModelKind::kGptStream, false, 0.2},
                        {ModelKind::kGptWindow, true, 0.2}};
  const std::vector<std::string> goals = lines(kGoals);
  const std::string with_bad = goals[0] + "\n1e7 0 0\n" + goals[1] + "\n-3e7 1 1\n" + goals[2] + "\n";
  for (const Case& c : cases) {
    const std::string name =
        variantName(c.kind) + (c.nearest ? " --nearest" : "") + " mu " + std::to_string(c.friction);
    cli::IkOptions options;
    options.nearest = c.nearest;
    if (c.friction > 0.0) options.model.tendon_friction = c.friction;
    const auto run = [&](const std::string& input) {
      IkRollout rollout = cli::makeIkRollout(makePredictor(smallWeights(c.kind), "m"), options);
      std::istringstream in(input);
      std::ostringstream out, err;
      const int status = cli::runIk(rollout, in, out, err, c.nearest);
      return IkRun{status, lines(out.str()), lines(err.str())};
    };
    const IkRun clean = run(kGoals), noisy = run(with_bad);
    ASSERT_EQ(3u, clean.out.size()) << name;
    EXPECT_EQ(clean.out, noisy.out) << name;
    EXPECT_EQ(2, noisy.status) << name;
    ASSERT_EQ(clean.err.size() + 2, noisy.err.size()) << name;
    const auto refused = [&](int line, const std::string& input) {
      const std::string prefix = "line " + std::to_string(line) + ": the model refuses the goal: model input " + input;
      return std::any_of(noisy.err.begin(), noisy.err.end(), [&](const std::string& l) {
        return l.compare(0, prefix.size(), prefix) == 0 && l.find("is outside the range the model accepts") != l.npos;
      });
    };
    EXPECT_TRUE(refused(2, "r_d.x = 1e+07")) << name;
    EXPECT_TRUE(refused(4, "r_d.x = -3e+07")) << name;
  }
}

// A model whose output overflows (NonFinitePrediction for an accepted input): each goal is a "line N:" skip, the run
// goes on to the end (exit 2).
TEST(RunIk, AModelThatFailsForEveryGoalSkipsEachLine) {
  WeightsFile w = smallWeights(ModelKind::kFfnn);
  for (NamedTensor& t : w.tensors)
    if (t.name.size() > 7 && t.name.compare(t.name.size() - 7, 7, ".weight") == 0)
      for (float& v : t.data) v = 3e38f;
  IkRollout rollout = cli::makeIkRollout(makePredictor(w, "overflowing"), cli::IkOptions{});
  const IkRun run = runIkOn(rollout, kGoals);
  EXPECT_EQ(2, run.status);
  EXPECT_TRUE(run.out.empty());
  ASSERT_EQ(3u, run.err.size());
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_EQ(
        "line " + std::to_string(i + 1) + ": the model refuses the goal: the FFNN produced a non-finite prediction",
        run.err[i]);
}

TEST(TensionPredictor, RejectsNonFiniteInputWithoutTouchingTheHistory) {
  auto p = makePredictor(smallWeights(ModelKind::kGptStream), "stream");
  auto q = makePredictor(smallWeights(ModelKind::kGptStream), "stream");
  const Eigen::Vector3d r(0.6, 0, 0), g(0.5, 0.1, 0);
  EXPECT_THROW(p->predict(r, Eigen::Vector4d::Constant(NAN), g), std::invalid_argument);
  EXPECT_THROW(p->predict(r, Eigen::Vector4d::Zero(), Eigen::Vector3d(0.5, INFINITY, 0)), std::invalid_argument);
  EXPECT_EQ(q->predict(r, Eigen::Vector4d::Zero(), g), p->predict(r, Eigen::Vector4d::Zero(), g));
}

TEST(TensionPredictor, VariantNamesRoundTripAndShippedPathsFollowTheEnvironment) {
  for (ModelKind k : {ModelKind::kGptWindow, ModelKind::kGptStream, ModelKind::kFfnn})
    EXPECT_EQ(k, parseVariant(variantName(k)).value());
  EXPECT_FALSE(parseVariant("gpt").has_value());
  ::setenv("KT_INVERSE_MODEL_DIR", "/some/dir", 1);
  EXPECT_EQ("/some/dir/kt_stream.ktw", shippedModelPath(ModelKind::kGptStream));
  EXPECT_EQ("/some/dir/ffnn.ktw", shippedModelPath(ModelKind::kFfnn));
  ::unsetenv("KT_INVERSE_MODEL_DIR");
  EXPECT_NE(std::string::npos, shippedModelPath(ModelKind::kGptWindow).find("/models/kt_window.ktw"));
}

// --model NAME: the .ktw files of the model folder by name; a '/' or the .ktw suffix makes a path; an unknown name is
// refused with the names there are. kt_ik runs a named model with the variant of its file.
TEST(ModelNames, ResolveInTheModelFolderAndAnUnknownNameListsThem) {
  const std::string dir = "/tmp/test_kt_ik_models_" + std::to_string(::getpid());
  ASSERT_EQ(0, ::mkdir(dir.c_str(), 0700));
  writeWeights(dir + "/ffnn_mixture.ktw", smallWeights(ModelKind::kFfnn));
  writeWeights(dir + "/kt_stream_mixture_mu02.ktw", smallWeights(ModelKind::kGptStream));
  std::FILE* notes = std::fopen((dir + "/README.md").c_str(), "w");
  ASSERT_NE(nullptr, notes);
  std::fclose(notes);
  ::setenv("KT_INVERSE_MODEL_DIR", dir.c_str(), 1);
  EXPECT_EQ(dir, shippedModelDir());
  EXPECT_EQ((std::vector<std::string>{"ffnn_mixture", "kt_stream_mixture_mu02"}), shippedModelNames());
  EXPECT_EQ(dir + "/ffnn_mixture.ktw", resolveModelPath("ffnn_mixture"));
  EXPECT_EQ("elsewhere.ktw", resolveModelPath("elsewhere.ktw"));
  EXPECT_EQ("./ffnn_mixture", resolveModelPath("./ffnn_mixture"));
  EXPECT_EQ(dir + "/ffnn_mixture.ktw", cli::resolveModel(cli::parseIkArgs({"--model", "ffnn_mixture"}).options).first);
  try {
    resolveModelPath("kt_stream_mixture_mu2");
    ADD_FAILURE() << "an unknown name resolved";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ("model 'kt_stream_mixture_mu2' is not a shipped model's name (no " + dir +
                  "/kt_stream_mixture_mu2.ktw); the models in " + dir +
                  " are: ffnn_mixture, kt_stream_mixture_mu02 (a file path has a '/' or ends in .ktw)",
              e.what());
  }
  EXPECT_THROW(resolveModelPath(""), std::invalid_argument);

  const std::string bin = std::string("'") + KT_IK_BINARY + "'";
  const auto named = kt_common::runProcess(bin + " --model ffnn_mixture --no-refine", kGoals);
  EXPECT_EQ(0, named.status) << named.err;
  EXPECT_EQ(3u, lines(named.out).size()) << named.out;
  const auto unknown = kt_common::runProcess(bin + " --model kt_stream_mixture_mu2", kGoals);
  EXPECT_EQ(1, unknown.status);
  EXPECT_NE(std::string::npos, unknown.err.find("are: ffnn_mixture, kt_stream_mixture_mu02")) << unknown.err;
  EXPECT_TRUE(unknown.out.empty());
  ::unsetenv("KT_INVERSE_MODEL_DIR");
  for (const char* file : {"/ffnn_mixture.ktw", "/kt_stream_mixture_mu02.ktw", "/README.md"})
    std::remove((dir + file).c_str());
  ::rmdir(dir.c_str());
  EXPECT_TRUE(shippedModelNames().size() >= 3u);  // the package's kt_stream, kt_window, ffnn at least
}

// An install space: kt_ik loading libkt_inverse_runtime.so from PREFIX/lib runs the models of
// PREFIX/share/kt_inverse/models, not the source tree's; without that folder, the source tree's.
TEST(ModelNames, AnInstallSpaceRunsTheModelsInstalledBesideItsLibrary) {
  Dl_info info;
  ASSERT_NE(0, dladdr(reinterpret_cast<void*>(&shippedModelDir), &info));
  const std::string library = info.dli_fname;
  ASSERT_NE(std::string::npos, library.find("libkt_inverse_runtime.so")) << library;
  char tmp[] = "/tmp/test_kt_ik_prefix_XXXXXX";
  ASSERT_NE(nullptr, ::mkdtemp(tmp));
  const std::filesystem::path prefix = tmp;
  const std::filesystem::path models = prefix / "share" / "kt_inverse" / "models";
  std::filesystem::create_directories(prefix / "lib");
  std::filesystem::create_directories(models);
  std::filesystem::copy_file(library, prefix / "lib" / std::filesystem::path(library).filename());
  writeWeights((models / "ffnn_installed.ktw").string(), smallWeights(ModelKind::kFfnn));

  const std::string bin =
      "env -u KT_INVERSE_MODEL_DIR LD_LIBRARY_PATH='" + (prefix / "lib").string() + "' '" + KT_IK_BINARY + "'";
  const auto installed = kt_common::runProcess(bin + " --model no_such_model", kGoals);
  EXPECT_EQ(1, installed.status);
  EXPECT_NE(std::string::npos, installed.err.find("the models in " + models.string() + " are: ffnn_installed ("))
      << installed.err;
  const auto named = kt_common::runProcess(bin + " --model ffnn_installed --no-refine", kGoals);
  EXPECT_EQ(0, named.status) << named.err;
  EXPECT_EQ(3u, lines(named.out).size()) << named.out;

  std::filesystem::remove_all(prefix / "share");
  const auto source = kt_common::runProcess(bin + " --model no_such_model", kGoals);
  EXPECT_EQ(1, source.status);
  EXPECT_EQ(std::string::npos, source.err.find(prefix.string())) << source.err;
  EXPECT_NE(std::string::npos, source.err.find("/models are: ffnn, ")) << source.err;
  std::filesystem::remove_all(prefix);
}

TEST(ParseIkArgs, AcceptsModelVariantAndSimulatorFlagsAndRejectsTheRest) {
  const cli::IkArgs ok = cli::parseIkArgs({"--model", "m.ktw", "--variant=stream", "--gravity", "0", "--nodes=31"});
  ASSERT_TRUE(ok.error.empty()) << ok.error;
  EXPECT_EQ("m.ktw", ok.options.model_file);
  EXPECT_EQ(ModelKind::kGptStream, ok.options.variant.value());
  EXPECT_EQ(0.0, ok.options.model.model().environment.gravity);
  EXPECT_EQ(31, ok.options.model.solverOptions().nodes);
  EXPECT_EQ("--variant: 'gpt' is not one of window, stream, ffnn", cli::parseIkArgs({"--variant", "gpt"}).error);
  EXPECT_EQ("--model needs a value", cli::parseIkArgs({"--model"}).error);
  EXPECT_EQ("unknown option '--bogus'", cli::parseIkArgs({"--bogus"}).error);
  const auto shipped = cli::resolveModel(cli::parseIkArgs({}).options);
  EXPECT_EQ(shippedModelPath(kDefaultVariant), shipped.first);
  EXPECT_EQ(kDefaultVariant, shipped.second.value());
  const auto given = cli::resolveModel(cli::parseIkArgs({"--model", "x.ktw"}).options);
  EXPECT_EQ("x.ktw", given.first);
  EXPECT_FALSE(given.second.has_value());
}

TEST(KtIkBinary, RunsAGivenModelWithSimulatorFlags) {
  const std::string model = writeWeightsFile(ModelKind::kGptWindow);
  const std::string bin = std::string("'") + KT_IK_BINARY + "'";
  // The raw model output (--no-refine): without gravity the goals (tips in water) are not on the limb's surface.
  const auto run =
      kt_common::runProcess(bin + " --model '" + model + "' --no-refine --gravity 0 --nodes 13", kGoals + "0.5 x 0\n");
  EXPECT_EQ(2, run.status) << run.err;
  EXPECT_EQ(3u, lines(run.out).size()) << run.out;
  EXPECT_EQ(std::string(KT_IK_BINARY) + ": warning: --nodes 13 is below 22: tips may be off by more than 0.05 mm " +
                "(2.1 mm at 10 nodes, 278 mm at 2)\nline 4: y ('x') is not a finite number\n",
            run.err);
  for (const std::string& l : lines(run.out)) EXPECT_EQ(7u, numbers(l).size()) << l;

  const auto wrong_kind = kt_common::runProcess(bin + " --model '" + model + "' --variant ffnn", kGoals);
  EXPECT_EQ(1, wrong_kind.status);
  EXPECT_NE(std::string::npos, wrong_kind.err.find(model + ": holds a window model, not the ffnn model"))
      << wrong_kind.err;
  EXPECT_TRUE(wrong_kind.out.empty());
  std::remove(model.c_str());

  const auto missing = kt_common::runProcess(bin + " --model /nonexistent/model.ktw", kGoals);
  EXPECT_EQ(1, missing.status);
  EXPECT_NE(std::string::npos, missing.err.find("/nonexistent/model.ktw")) << missing.err;
  const auto usage = kt_common::runProcess(bin + " --nodes 1", kGoals);
  EXPECT_EQ(1, usage.status);
  const auto help = kt_common::runProcess(bin + " --help", "");
  EXPECT_EQ(0, help.status);
  EXPECT_NE(std::string::npos, help.out.find("--variant")) << help.out;
}

TEST(KtIkBinary, TheShippedModelsLoadAndReachGoalsFromTheRestState) {
  const std::string bin = std::string("'") + KT_IK_BINARY + "'";
  for (const char* variant : {"", " --variant window", " --variant stream", " --variant ffnn"}) {
    const auto run = kt_common::runProcess(bin + variant, kGoals);
    ASSERT_EQ(0, run.status) << variant << ": " << run.err;
    const std::vector<std::string> out = lines(run.out);
    ASSERT_EQ(3u, out.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
      const std::vector<double> v = numbers(out[i]);
      ASSERT_EQ(7u, v.size());
      // Refined on the limb model, the tip reaches these reachable goals (printed to 1 um) within 0.01 mm.
      const Eigen::Vector3d goal(numbers(lines(kGoals)[i]).data());
      EXPECT_LT((Eigen::Vector3d(v[4], v[5], v[6]) - goal).norm(), 1e-5) << variant << " goal " << i;
    }
  }
}

// Without --model, a limb with tendon friction (--tendon-friction or --limb) runs the variant's shipped model trained
// for it, named on stderr with the reason; a frictionless limb runs the paper model as before, silently; --model
// wins. The planner of a limb with friction starts from the shipped maneuver experience of its limb, also named.
TEST(KtIkBinary, AFrictionLimbRunsTheShippedModelTrainedForItsFriction) {
  const auto resolved = [](const std::vector<std::string>& args) {
    std::string note;
    const std::string path = cli::resolveModel(cli::parseIkArgs(args).options, &note).first;
    return std::make_pair(path.substr(path.rfind('/') + 1), note);
  };
  EXPECT_EQ("kt_stream_mixture_mu02.ktw", resolved({"--tendon-friction", "0.2"}).first);
  EXPECT_EQ("ffnn_mixture_mu02.ktw", resolved({"--tendon-friction", "0.2", "--variant", "ffnn"}).first);
  EXPECT_EQ(std::make_pair(std::string("kt_stream.ktw"), std::string()), resolved({}));
  EXPECT_EQ(std::make_pair(std::string("kt_stream.ktw"), std::string()),
            resolved({"--tendon-friction", "0.2", "--model", "kt_stream"}));

  const std::string bin = std::string("'") + KT_IK_BINARY + "'";
  const std::string limb = ::testing::TempDir() + "test_kt_ik_limb_mu02.yaml";
  std::FILE* f = std::fopen(limb.c_str(), "w");
  ASSERT_NE(nullptr, f);
  std::fputs("tendon_friction: 0.2\n", f);
  std::fclose(f);
  // ... and the planner starts from the shipped maneuver experience of that limb.
  const std::string experience = shippedModelDir() + "/maneuvers_mu02.csv";
  const std::string expected = std::string(KT_IK_BINARY) + ": model kt_stream_mixture_mu02 (" + shippedModelDir() +
                               "/kt_stream_mixture_mu02.ktw), the shipped stream model trained for tendon_friction "
                               "0.2, the limb's; --model chooses another\n" +
                               KT_IK_BINARY + ": maneuver experience " + experience + ": " +
                               std::to_string(readExperienceFile(experience).size()) +
                               " solved maneuvers of this limb\n";
  for (const std::string& flags : {std::string(" --tendon-friction 0.2"), " --limb '" + limb + "'"}) {
    const auto run = kt_common::runProcess(bin + flags, "");
    EXPECT_EQ(0, run.status) << flags << ": " << run.err;
    EXPECT_EQ(expected, run.err) << flags;
  }
  std::remove(limb.c_str());
  const auto nearest = kt_common::runProcess(bin + " --tendon-friction 0.3 --variant window", "");
  EXPECT_EQ(0, nearest.status) << nearest.err;
  EXPECT_NE(std::string::npos, nearest.err.find("model kt_window_mixture_mu02 ("));
  EXPECT_NE(std::string::npos, nearest.err.find("the nearest to the limb's 0.3")) << nearest.err;
  EXPECT_NE(std::string::npos, nearest.err.find(": no shipped maneuver experience is of this limb (" + experience +
                                                ": maneuver 1 is not of this limb: its tip solved on this limb is "))
      << nearest.err;
  const auto given = kt_common::runProcess(bin + " --tendon-friction 0.2 --model kt_stream", "");
  EXPECT_EQ(0, given.status) << given.err;
  EXPECT_EQ(expected.substr(expected.find('\n') + 1), given.err);  // the experience is the limb's
  const auto frictionless = kt_common::runProcess(bin, "");
  EXPECT_EQ(0, frictionless.status) << frictionless.err;
  EXPECT_EQ("", frictionless.err);
}

TEST(ParseIkArgs, RefinementFlags) {
  const cli::IkArgs defaults = cli::parseIkArgs({});
  EXPECT_TRUE(defaults.options.refine);
  EXPECT_FALSE(defaults.options.nearest);
  EXPECT_EQ(Redundancy::kMinTension, defaults.options.refiner.redundancy);
  const cli::IkArgs raw = cli::parseIkArgs({"--no-refine"});
  EXPECT_TRUE(raw.error.empty()) << raw.error;
  EXPECT_FALSE(raw.options.refine);
  const cli::IkArgs pre = cli::parseIkArgs({"--redundancy=pretension=2.5", "--nearest"});
  EXPECT_TRUE(pre.error.empty()) << pre.error;
  EXPECT_EQ(Redundancy::kPretension, pre.options.refiner.redundancy);
  EXPECT_EQ(2.5, pre.options.refiner.pretension);
  EXPECT_TRUE(pre.options.nearest);
  EXPECT_EQ(Redundancy::kMinChange, cli::parseIkArgs({"--redundancy", "min_change"}).options.refiner.redundancy);
  EXPECT_EQ("--redundancy: redundancy 'least' is not one of min_tension, min_change, pretension[=N]",
            cli::parseIkArgs({"--redundancy", "least"}).error);
  EXPECT_NE(std::string::npos,
            cli::parseIkArgs({"--redundancy", "pretension=12"}).error.find("pretension must be within [0, 10"));
  EXPECT_TRUE(cli::parseIkArgs({"--redundancy", "pretension=3", "--max-tension", "5"}).error.empty());
  EXPECT_EQ("--nearest needs the refinement (drop --no-refine)", cli::parseIkArgs({"--nearest", "--no-refine"}).error);
  EXPECT_EQ("--no-refine takes no value", cli::parseIkArgs({"--no-refine=1"}).error);
}

TEST(RunIk, RefinedTensionsReachTheGoalAndAnUnreachableGoalGetsItsNearestTip) {
  cli::IkOptions options;  // refine, min_tension
  IkRollout rollout = cli::makeIkRollout(makePredictor(smallWeights(ModelKind::kGptStream), "stream"), options);
  // Two reachable goals around an unreachable one (the example near the base in exact_ik.md, and one farther from the
  // base than the limb is long: with refinement both are answered with their nearest reachable tip).
  const IkRun run = runIkOn(rollout, "0.212509 0.070823 0.177035\n0.3 0 0\n0 0 0.9\n0.197081 -0.181597 -0.051888\n");
  EXPECT_EQ(3, run.status);
  ASSERT_EQ(4u, run.out.size());
  ASSERT_EQ(2u, run.err.size());
  auto solver = kt_cosserat_sim::makeForwardSolver(options.model.model(), options.model.solverOptions());
  const std::vector<Eigen::Vector3d> goals = {Eigen::Vector3d(0.212509, 0.070823, 0.177035), Eigen::Vector3d(0.3, 0, 0),
                                              Eigen::Vector3d(0, 0, 0.9),
                                              Eigen::Vector3d(0.197081, -0.181597, -0.051888)};
  for (std::size_t i = 0; i < goals.size(); ++i) {
    const std::vector<double> v = numbers(run.out[i]);
    ASSERT_EQ(7u, v.size()) << run.out[i];
    const Eigen::Vector4d printed(v[0], v[1], v[2], v[3]);
    const Eigen::Vector3d tip(v[4], v[5], v[6]);
    EXPECT_GE(printed.minCoeff(), 0.0);
    EXPECT_LE(printed.maxCoeff(), options.model.model().max_tension);
    EXPECT_LT((solver->solve(printed).tipPosition() - tip).norm(), 1e-7);
    const double distance = (tip - goals[i]).norm();
    if (i == 0 || i == 3) {
      EXPECT_LT(distance, 1e-5) << "goal " << i;
      continue;
    }
    // "line N: unreachable, nearest reachable tip x y z at D mm": the printed tip and its distance.
    const std::string& e = run.err[i - 1];
    const std::string prefix = "line " + std::to_string(i + 1) + ": unreachable, nearest reachable tip ";
    ASSERT_EQ(0u, e.find(prefix)) << e;
    const std::vector<double> reported = numbers(e.substr(prefix.size()));
    ASSERT_EQ(3u, reported.size()) << e;  // "x y z" then "at D mm" stops the numbers
    EXPECT_LT((Eigen::Vector3d(reported[0], reported[1], reported[2]) - tip).norm(), 1e-6) << e;
    const std::size_t at = e.find(" at ");
    ASSERT_NE(std::string::npos, at) << e;
    EXPECT_NEAR(1e3 * distance, std::stod(e.substr(at + 4)), 1e-3) << e;
    EXPECT_EQ(" mm", e.substr(e.size() - 3)) << e;
    EXPECT_GT(distance, 0.1) << "goal " << i;  // far off the surface of tips
  }
}

TEST(RunIk, NearestPrintsTheNearestReachableTipAndItsDistance) {
  cli::IkOptions options;
  options.nearest = true;
  IkRollout rollout = cli::makeIkRollout(makePredictor(smallWeights(ModelKind::kFfnn), "ffnn"), options);
  std::istringstream in("0.540994 0.123904 0.123913\n0.3 0 0\n");
  std::ostringstream out, err;
  EXPECT_EQ(0, cli::runIk(rollout, in, out, err, true));
  EXPECT_TRUE(err.str().empty()) << err.str();
  const std::vector<std::string> got = lines(out.str());
  ASSERT_EQ(2u, got.size());
  const std::vector<double> reached = numbers(got[0]), nearest = numbers(got[1]);
  ASSERT_EQ(4u, reached.size());
  ASSERT_EQ(4u, nearest.size());
  EXPECT_LT(
      (Eigen::Vector3d(reached[0], reached[1], reached[2]) - Eigen::Vector3d(0.540994, 0.123904, 0.123913)).norm(),
      1e-5);
  // The distance is printed whether or not it is within the reach tolerance.
  EXPECT_NEAR(
      (Eigen::Vector3d(reached[0], reached[1], reached[2]) - Eigen::Vector3d(0.540994, 0.123904, 0.123913)).norm(),
      reached[3], 1e-9);
  const Eigen::Vector3d tip(nearest[0], nearest[1], nearest[2]);
  EXPECT_NEAR((tip - Eigen::Vector3d(0.3, 0, 0)).norm(), nearest[3], 1e-9);
  EXPECT_GT(nearest[3], 0.1);
}

TEST(ParseIkArgs, ReachTolerance) {
  EXPECT_EQ(5e-5, cli::parseIkArgs({}).options.refiner.reach_tolerance);
  const cli::IkArgs strict = cli::parseIkArgs({"--reach-tolerance", "1e-6"});
  ASSERT_TRUE(strict.error.empty()) << strict.error;
  EXPECT_EQ(1e-6, strict.options.refiner.reach_tolerance);
  EXPECT_EQ(0.0, cli::parseIkArgs({"--reach-tolerance=0"}).options.refiner.reach_tolerance);
  EXPECT_EQ("--reach-tolerance needs a value", cli::parseIkArgs({"--reach-tolerance"}).error);
  for (const char* bad : {"-1e-6", "nan", "inf", "0.002", "1e-5m"}) {
    const std::string error = cli::parseIkArgs({"--reach-tolerance", bad}).error;
    EXPECT_EQ(0u, error.find("--reach-tolerance: ")) << bad << ": " << error;
  }
  EXPECT_NE(std::string::npos, cli::parseIkArgs({"--reach-tolerance", "-1"}).error.find("within [0, 0.001] m"));
}

// A goal 0.02 mm off the reachable set (on the side away from the co-contractions' shell): reached within the default
// reach tolerance (exit 0, its distance on stderr), unreachable with --reach-tolerance 1e-6 (exit 3); the same
// stdout either way, and --nearest prints the distance.
TEST(KtIkBinary, AGoalWithinTheReachToleranceIsReachedAndItsDistanceReported) {
  const ModelFlags flags;
  auto solver = kt_cosserat_sim::makeForwardSolver(flags.model(), flags.solverOptions());
  const auto tip = [&](const Eigen::Vector4d& T) { return Eigen::Vector3d(solver->solve(T).tipPosition()); };
  const Eigen::Vector4d T(2, 0, 0, 3);
  const Eigen::Vector3d on = tip(T);
  Eigen::Vector3d normal = (tip(Eigen::Vector4d(2.02, 0, 0, 3)) - on).cross(tip(Eigen::Vector4d(2, 0, 0, 3.02)) - on);
  normal.normalize();
  if ((tip(T + Eigen::Vector4d::Constant(3)) - on).dot(normal) > 0.0) normal = -normal;
  const Eigen::Vector3d goal = on + 2e-5 * normal;
  char line[128];
  std::snprintf(line, sizeof line, "%.12g %.12g %.12g\n", goal.x(), goal.y(), goal.z());

  const std::string bin = std::string("'") + KT_IK_BINARY + "'";
  const auto reached = kt_common::runProcess(bin, line),
             strict = kt_common::runProcess(bin + " --reach-tolerance 1e-6", line);
  EXPECT_EQ(0, reached.status) << reached.err;
  EXPECT_EQ(3, strict.status) << strict.err;
  EXPECT_EQ(reached.out, strict.out);
  ASSERT_EQ(1u, lines(reached.out).size()) << reached.out;
  const std::vector<double> v = numbers(lines(reached.out)[0]);
  ASSERT_EQ(7u, v.size());
  const double distance = (Eigen::Vector3d(v[4], v[5], v[6]) - goal).norm();
  EXPECT_NEAR(distance, 2e-5, 2e-6);
  const std::string prefix = "line 1: reached within the reach tolerance of 0.050 mm: nearest reachable tip ";
  EXPECT_EQ(0u, reached.err.find(prefix)) << reached.err;
  const std::size_t at = reached.err.find(" at ");
  ASSERT_NE(std::string::npos, at) << reached.err;
  EXPECT_NEAR(1e3 * distance, std::stod(reached.err.substr(at + 4)), 1e-3) << reached.err;
  EXPECT_EQ(0u, strict.err.find("line 1: unreachable, nearest reachable tip ")) << strict.err;

  const auto nearest = kt_common::runProcess(bin + " --nearest", line);
  EXPECT_EQ(0, nearest.status) << nearest.err;
  const std::vector<double> n = numbers(nearest.out);
  ASSERT_EQ(4u, n.size()) << nearest.out;
  EXPECT_NEAR(n[3], (Eigen::Vector3d(n[0], n[1], n[2]) - goal).norm(), 1e-9);
  EXPECT_NEAR(n[3], 2e-5, 2e-6);
}

TEST(KtIkBinary, MinimalTensionPullsLessThanTheRawModel) {
  const std::string bin = std::string("'") + KT_IK_BINARY + "'";
  const auto refined = kt_common::runProcess(bin, kGoals), raw = kt_common::runProcess(bin + " --no-refine", kGoals);
  ASSERT_EQ(0, refined.status) << refined.err;
  ASSERT_EQ(0, raw.status) << raw.err;
  const auto total = [](const std::string& out) {
    double sum = 0.0;
    for (const std::string& l : lines(out)) {
      const std::vector<double> v = numbers(l);
      for (int i = 0; i < 4; ++i) sum += v[static_cast<std::size_t>(i)];
    }
    return sum;
  };
  EXPECT_LT(total(refined.out), total(raw.out)) << refined.out << raw.out;
  const auto unreachable = kt_common::runProcess(bin, "0.3 0 0\n");
  EXPECT_EQ(3, unreachable.status);
  EXPECT_NE(std::string::npos, unreachable.err.find("line 1: unreachable, nearest reachable tip")) << unreachable.err;
  EXPECT_EQ(1u, lines(unreachable.out).size());
}

// The shipped model: a far goal between two good ones is "line 2: ..." (exit 2), and the third line's answer is the
// answer of the same goals without it.
TEST(KtIkBinary, AFarGoalIsSkippedAndTheNextGoalGetsItsNormalAnswer) {
  const std::string bin = std::string("'") + KT_IK_BINARY + "'";
  const std::string goal = lines(kGoals)[0] + "\n";
  const auto noisy = kt_common::runProcess(bin, goal + "1e7 0 0\n" + goal),
             clean = kt_common::runProcess(bin, goal + goal);
  ASSERT_EQ(0, clean.status) << clean.err;
  EXPECT_EQ(2, noisy.status) << noisy.err;
  EXPECT_EQ(2u, lines(noisy.out).size()) << noisy.out;
  EXPECT_EQ(clean.out, noisy.out);
  EXPECT_EQ(0u, noisy.err.find("line 2: the model refuses the goal: model input r_d.x = 1e+07 is outside the range"))
      << noisy.err;
}

// --limb FILE: the simulated limb (and the refiner's model) is the file's. Tips of the stiffer limb (3 6 1 2 N and
// 1 1 5 3 N) are off the default limb's reachable surface (its weight sags it differently: 8.6 mm away), and on the
// file's limb's: kt_ik with --limb reaches them, without it reports them unreachable (exit 3).
TEST(KtIkBinary, RunsTheLimbOfALimbFile) {
  const std::string bin = std::string("'") + KT_IK_BINARY + "'";
  const std::string limb = "/tmp/test_kt_ik_" + std::to_string(::getpid()) + "_stiff.yaml";
  kt_common::runProcess("printf 'material:\\n  youngs_modulus: 87500.0\\n' > '" + limb + "'", "");
  kt_cosserat_sim::LimbModel stiff_model;
  stiff_model.material.youngs_modulus = 87500.0;
  auto solver = kt_cosserat_sim::makeForwardSolver(stiff_model, kt_cosserat_sim::SolverOptions{});
  std::string goals;
  std::vector<Eigen::Vector3d> tips;
  for (const kt_cosserat_sim::Tensions& T :
       {kt_cosserat_sim::Tensions(3, 6, 1, 2), kt_cosserat_sim::Tensions(1, 1, 5, 3)}) {
    tips.push_back(solver->solve(T).tipPosition());
    char line[128];
    std::snprintf(line, sizeof line, "%.9f %.9f %.9f\n", tips.back().x(), tips.back().y(), tips.back().z());
    goals += line;
  }
  const auto base = kt_common::runProcess(bin + " --variant ffnn", goals);
  const auto stiff = kt_common::runProcess(bin + " --variant ffnn --limb '" + limb + "'", goals);
  EXPECT_EQ(3, base.status) << base.err;
  EXPECT_NE(std::string::npos, base.err.find("line 1: unreachable")) << base.err;
  ASSERT_EQ(0, stiff.status) << stiff.err;
  const std::vector<std::string> b = lines(stiff.out);
  ASSERT_EQ(2u, b.size());
  for (std::size_t i = 0; i < b.size(); ++i) {
    const std::vector<double> v = numbers(b[i]);
    ASSERT_EQ(7u, v.size());
    EXPECT_LT((Eigen::Vector3d(v[4], v[5], v[6]) - tips[i]).norm(), 1e-5) << "goal " << i;
  }
  std::remove(limb.c_str());
  const auto bad = kt_common::runProcess(bin + " --limb '" + limb + "'", goals);  // removed: cannot open
  EXPECT_EQ(1, bad.status);
  EXPECT_NE(std::string::npos, bad.err.find(limb + ": cannot open: No such file or directory")) << bad.err;
  EXPECT_TRUE(bad.out.empty());
}

// The planner's experience as a process: a run saves it (--save-experience), a later run starts from it
// (--experience, named on stderr) and saves it with its own maneuvers after; an existing output, an output that is
// the input, a missing file, another limb's file and the flags without friction or maneuvers are refused before any
// goal is answered (exit 1, nothing on stdout).
TEST(KtIkBinary, SavesTheManeuverExperienceAndStartsFromASavedOne) {
  const std::string bin = std::string("'") + KT_IK_BINARY + "' --variant ffnn";
  const std::string dir = ::testing::TempDir() + "test_kt_ik_experience_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string first = dir + "/first.csv", second = dir + "/second.csv";
  kt_cosserat_sim::LimbModel limb;
  limb.tendon_friction = 0.2;
  test::FrictionGoals source(limb, 11);
  std::string goals;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d goal = source.next();
    char line[128];
    std::snprintf(line, sizeof line, "%.12g %.12g %.12g\n", goal.x(), goal.y(), goal.z());
    goals += line;
  }
  const auto saved =
      kt_common::runProcess(bin + " --tendon-friction 0.2 --no-experience --save-experience '" + first + "'", goals);
  ASSERT_EQ(0, saved.status) << saved.err;
  EXPECT_EQ(std::string::npos, saved.err.find("maneuver experience")) << saved.err;
  EXPECT_EQ(4u, lines(saved.out).size());
  const std::vector<SolvedManeuver> mine = readExperienceFile(first);
  ASSERT_GE(mine.size(), 1u);
  ASSERT_LE(mine.size(), 4u);

  const auto again = kt_common::runProcess(
      bin + " --tendon-friction 0.2 --experience '" + first + "' --save-experience '" + second + "'", goals);
  ASSERT_EQ(0, again.status) << again.err;
  EXPECT_NE(std::string::npos, again.err.find(": maneuver experience " + first + ": " + std::to_string(mine.size()) +
                                              " solved maneuvers of this limb\n"))
      << again.err;
  const std::vector<SolvedManeuver> both = readExperienceFile(second);
  ASSERT_GT(both.size(), mine.size());
  for (std::size_t k = 0; k < mine.size(); ++k) {  // the loaded ones first, as they were
    EXPECT_EQ(mine[k].release, both[k].release) << k;
    EXPECT_EQ(mine[k].overshoot, both[k].overshoot) << k;
    EXPECT_EQ(mine[k].tip, both[k].tip) << k;
    EXPECT_EQ(mine[k].jacobian, both[k].jacobian) << k;
  }

  const auto refused = [&](const std::string& flags, const std::string& message) {
    const auto run = kt_common::runProcess(bin + " " + flags, goals);
    EXPECT_EQ(1, run.status) << flags << ": " << run.err;
    EXPECT_EQ("", run.out) << flags;
    EXPECT_NE(std::string::npos, run.err.find(message)) << flags << ": " << run.err;
  };
  refused("--tendon-friction 0.2 --save-experience '" + first + "'", "--save-experience: ");
  refused("--tendon-friction 0.2 --experience '" + first + "' --save-experience '" + first + "'",
          "--save-experience: ");
  refused("--tendon-friction 0.2 --save-experience /dev/null", "--save-experience: ");
  refused("--tendon-friction 0.2 --experience '" + dir + "/none.csv'",
          "--experience " + dir + "/none.csv: no such file");
  refused("--tendon-friction 0.3 --experience '" + first + "'", "--experience " + first + ": maneuver ");
  refused("--tendon-friction 0.2 --experience '" + dir + "'", "not a regular file");
  refused("--experience '" + first + "'", "--experience needs tendon friction");
  refused("--save-experience '" + dir + "/x.csv'", "--save-experience needs tendon friction");
  refused("--tendon-friction 0.2 --no-maneuvers --experience '" + first + "'", "(drop --no-maneuvers)");
  refused("--tendon-friction 0.2 --no-refine --save-experience '" + dir + "/x.csv'", "(drop --no-refine)");
  refused("--tendon-friction 0.2 --experience '" + first + "' --no-experience", "exclude each other");
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.csv"));
  std::filesystem::remove_all(dir);
}

// With tendon friction (mu = 0.2) the rollout refines each step from the simulator's friction state and carries that
// state to the next step: a walk of goals (small tension steps without co-contraction, both ways, each applied from
// the rollout's own state so that it is reachable) is reached at every step within the refiner's tolerance, by the
// simulator's tip; the state after each step is the one its tensions leave; reset() puts it back at rest.
TEST(IkRollout, WithFrictionAWalkOfGoalsIsReachedFromTheCarriedState) {
  ModelFlags flags;
  flags.tendon_friction = 0.2;
  IkRollout rollout(makePredictor(smallWeights(ModelKind::kFfnn), "ffnn"), flags, RefinerOptions{});
  auto goals = kt_cosserat_sim::makeForwardSolver(flags.model(), flags.solverOptions());
  const double steps[][2] = {{1.0, 0.5},   {0.3, 0.2}, {0.2, -0.3}, {-0.4, -0.2}, {-0.3, 0.4}, {0.5, 0.1},
                             {-0.2, -0.5}, {0.1, 0.3}, {-0.3, 0.2}, {0.4, -0.1},  {0.2, 0.2},  {-0.5, -0.3}};
  Eigen::Vector2d d(1.5, -0.5);
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& s : steps) {
      d += Eigen::Vector2d(s[0], s[1]);
      const Eigen::Vector4d T(std::max(d(0), 0.0), std::max(d(1), 0.0), std::max(-d(0), 0.0), std::max(-d(1), 0.0));
      const kt_cosserat_sim::FrictionState before = rollout.frictionState();
      goals->setFrictionState(before);
      const Eigen::Vector3d goal = goals->solve(T).tipPosition();
      const RolloutStep step = rollout.step(goal);
      ASSERT_TRUE(step.solved) << step.problem;
      ASSERT_TRUE(step.refined.has_value());
      EXPECT_EQ(RefineStatus::kReached, step.refined->status) << step.refined->message;
      EXPECT_LT((step.tip - goal).norm(), RefinerOptions{}.tip_tolerance + 1e-8) << d.transpose();
      // Every command of the step in order: an approach maneuver's, then the last.
      kt_cosserat_sim::FrictionState after = before;
      for (const Eigen::Vector4d& command : step.refined->approach)
        after = kt_cosserat_sim::nextFrictionState(after, command);
      after = kt_cosserat_sim::nextFrictionState(after, step.tensions);
      EXPECT_EQ(after.base_tensions, rollout.frictionState().base_tensions);
      EXPECT_TRUE(after.sliding == rollout.frictionState().sliding);
    }
    rollout.reset();  // the second pass from rest again
    EXPECT_EQ(Eigen::Vector4d::Zero(), rollout.frictionState().base_tensions);
    EXPECT_TRUE(rollout.frictionState().sliding == kt_cosserat_sim::FrictionState{}.sliding);
    d = Eigen::Vector2d(1.5, -0.5);
  }
}
