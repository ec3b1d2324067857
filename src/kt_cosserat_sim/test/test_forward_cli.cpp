// kt_forward: argument parsing, line parsing and messages in-process, and the built binary as a subprocess
// (exit status, order of the good lines, digits, the spec's worked examples, --gravity, --backbone).
#include "kt_cosserat_sim/forward_cli.hpp"
#include "kt_common/testing/run_process.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

using namespace kt_cosserat_sim;
using namespace kt_cosserat_sim::cli;

namespace {

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> result;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) result.push_back(line);
  return result;
}

Eigen::Vector3d parsePoint(const std::string& line) {
  std::istringstream in(line);
  Eigen::Vector3d p;
  in >> p.x() >> p.y() >> p.z();
  EXPECT_TRUE(in && (in >> std::ws).eof()) << "not 'x y z': '" << line << "'";
  return p;
}

// Significant digits of a printed number: digits of the mantissa without leading zeros.
int significantDigits(const std::string& token) {
  const std::string mantissa = token.substr(0, token.find_first_of("eE"));
  int digits = 0;
  bool leading = true;
  for (char c : mantissa) {
    if (!std::isdigit(static_cast<unsigned char>(c))) continue;
    if (leading && c == '0') continue;
    leading = false;
    ++digits;
  }
  return digits;
}

// Runs the built kt_forward with `args`, `input` on stdin.
kt_common::ProcessResult runBinary(const std::string& args, const std::string& input) {
  return kt_common::runProcess(std::string("'") + KT_FORWARD_BINARY + "' " + args, input);
}

}  // namespace

// ---- line parsing ----

TEST(ParseTensionLine, AcceptsFourNumbersSeparatedByBlanksAndTabs) {
  const TensionLine line = parseTensionLine("  1 2.5\t3e-1   4 ", 10.0);
  ASSERT_EQ(TensionLine::Kind::kTensions, line.kind) << line.problem;
  EXPECT_EQ(Tensions(1.0, 2.5, 0.3, 4.0), line.tensions);
}

TEST(ParseTensionLine, IgnoresCarriageReturnAndTrailingComment) {
  EXPECT_EQ(TensionLine::Kind::kTensions, parseTensionLine("1 2 3 4\r", 10.0).kind);
  const TensionLine line = parseTensionLine("1 2 3 4 # pull all", 10.0);
  ASSERT_EQ(TensionLine::Kind::kTensions, line.kind) << line.problem;
  EXPECT_EQ(Tensions(1.0, 2.0, 3.0, 4.0), line.tensions);
}

TEST(ParseTensionLine, SkipsBlankAndCommentLines) {
  for (const char* text : {"", "   ", "\t", "\r", "# a comment", "   # indented comment"}) {
    EXPECT_EQ(TensionLine::Kind::kSkip, parseTensionLine(text, 10.0).kind) << "'" << text << "'";
  }
}

TEST(ParseTensionLine, RejectsTheWrongNumberOfFields) {
  TensionLine line = parseTensionLine("1 2 3", 10.0);
  EXPECT_EQ(TensionLine::Kind::kError, line.kind);
  EXPECT_EQ("expected 4 tensions \"T1 T2 T3 T4\", got 3 fields", line.problem);
  line = parseTensionLine("1 2 3 4 5", 10.0);
  EXPECT_EQ(TensionLine::Kind::kError, line.kind);
  EXPECT_EQ("expected 4 tensions \"T1 T2 T3 T4\", got 5 fields", line.problem);
  EXPECT_EQ("expected 4 tensions \"T1 T2 T3 T4\", got 1 field", parseTensionLine("1,2,3,4", 10.0).problem);
}

TEST(ParseTensionLine, RejectsWhatIsNotANumber) {
  TensionLine line = parseTensionLine("1 x 3 4", 10.0);
  EXPECT_EQ(TensionLine::Kind::kError, line.kind);
  EXPECT_EQ("tension of tendon 2 ('x') is not a number", line.problem);
  EXPECT_EQ("tension of tendon 4 ('4N') is not a number", parseTensionLine("1 2 3 4N", 10.0).problem);
}

TEST(ParseTensionLine, RejectsNonFiniteNegativeAndTooLargeTensions) {
  for (const char* text : {"nan 0 0 0", "0 inf 0 0", "0 0 -inf 0", "0 0 0 1e999"}) {
    const TensionLine line = parseTensionLine(text, 10.0);
    EXPECT_EQ(TensionLine::Kind::kError, line.kind) << text;
    EXPECT_NE(std::string::npos, line.problem.find("not finite")) << text << ": " << line.problem;
  }
  TensionLine line = parseTensionLine("0 0 -0.5 0", 10.0);
  EXPECT_EQ(TensionLine::Kind::kError, line.kind);
  EXPECT_NE(std::string::npos, line.problem.find("tendon 3 is negative")) << line.problem;
  line = parseTensionLine("0 10.5 0 0", 10.0);
  EXPECT_EQ(TensionLine::Kind::kError, line.kind);
  EXPECT_NE(std::string::npos, line.problem.find("tendon 2 is 10.5 N, above the maximum of 10 N")) << line.problem;
  EXPECT_EQ(TensionLine::Kind::kTensions, parseTensionLine("10 0 0 0", 10.0).kind);
  EXPECT_EQ(TensionLine::Kind::kTensions, parseTensionLine("0 10.5 0 0", 20.0).kind);
}

// ---- arguments ----

TEST(ParseForwardArgs, DefaultsFollowTheContract) {
  const ForwardArgs args = parseForwardArgs({});
  ASSERT_TRUE(args.error.empty()) << args.error;
  const LimbFile limb = args.options.model.effectiveLimb();
  EXPECT_DOUBLE_EQ(1000.0, limb.model.environment.fluid_density);
  EXPECT_DOUBLE_EQ(9.81, limb.model.environment.gravity);
  EXPECT_DOUBLE_EQ(10.0, limb.model.max_tension);
  EXPECT_EQ(SolverOptions{}.nodes, limb.solver.nodes);
  EXPECT_EQ(AxialLaw::kInextensible, limb.model.axial_law);
  EXPECT_TRUE(args.options.model.limb_path.empty());
  EXPECT_FALSE(args.options.backbone);
  EXPECT_FALSE(args.options.help);
}

TEST(ParseForwardArgs, ReadsEveryFlagInBothSpellings) {
  const ForwardArgs args = parseForwardArgs(
      {"--fluid-density", "998.2", "--gravity=0", "--nodes", "81", "--extensible", "--backbone", "--max-tension=12.5"});
  ASSERT_TRUE(args.error.empty()) << args.error;
  const LimbFile limb = args.options.model.effectiveLimb();
  EXPECT_DOUBLE_EQ(998.2, limb.model.environment.fluid_density);
  EXPECT_DOUBLE_EQ(0.0, limb.model.environment.gravity);
  EXPECT_EQ(81, limb.solver.nodes);
  EXPECT_TRUE(args.options.backbone);
  EXPECT_DOUBLE_EQ(12.5, limb.model.max_tension);
  EXPECT_EQ(AxialLaw::kExtensible, args.options.model.model().axial_law);
  EXPECT_FALSE(args.options.model.model().environment.hasGravity());
}

TEST(ParseForwardArgs, ReportsBadFlags) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--frobnicate"}, "unknown option '--frobnicate'"},
      {{"stray"}, "unexpected argument 'stray'"},
      {{"--gravity"}, "--gravity needs a value"},
      {{"--gravity", "heavy"}, "--gravity: 'heavy' is not a finite number"},
      {{"--gravity", "-9.81"}, "--gravity -9.81 must be in [0, 100] m/s^2 (0 disables gravity)"},
      {{"--gravity", "1e308"}, "--gravity 1e+308 must be in [0, 100] m/s^2 (0 disables gravity)"},
      {{"--fluid-density", "1e308"}, "--fluid-density 1e+308 must be in [0, 25000] kg/m^3"},
      {{"--fluid-density", "nan"}, "--fluid-density: 'nan' is not a finite number"},
      {{"--max-tension", "0"}, "--max-tension 0 must be in (0, 1000] N"},
      {{"--max-tension", "1e300"}, "--max-tension 1e+300 must be in (0, 1000] N"},
      {{"--tendon-friction", "1.5"}, "--tendon-friction 1.5 must be in [0, 1]"},
      {{"--tendon-friction", "-0.1"}, "--tendon-friction -0.1 must be in [0, 1]"},
      // The value as it reads back, not rounded to six digits ("1 must be in [0, 1]").
      {{"--tendon-friction", "1.0000000000000002"}, "--tendon-friction 1.0000000000000002 must be in [0, 1]"},
      {{"--max-tension", "1000.0000000000001"}, "--max-tension 1000.0000000000001 must be in (0, 1000] N"},
      {{"--gravity", "100.00000000000001"},
       "--gravity 100.00000000000001 must be in [0, 100] m/s^2 (0 disables gravity)"},
      {{"--tendon-friction", "nan"}, "--tendon-friction: 'nan' is not a finite number"},
      {{"--nodes", "1"}, "--nodes: '1' is not an integer in [2, 10000]"},
      {{"--nodes", "4.5"}, "--nodes: '4.5' is not an integer in [2, 10000]"},
      {{"--nodes", "2147483647"}, "--nodes: '2147483647' is not an integer in [2, 10000]"},
      {{"--nodes", "10001"}, "--nodes: '10001' is not an integer in [2, 10000]"},
      {{"--backbone=yes"}, "--backbone takes no value"},
  };
  for (const auto& [args, message] : cases) {
    EXPECT_EQ(message, parseForwardArgs(args).error) << args.front();
  }
  EXPECT_TRUE(parseForwardArgs({"--help"}).options.help);
}

// --nodes 2147483647 once overflowed the section count (UBSan in two_stage_solver.cpp) before any check.
TEST(SolverOptionsValidation, BoundsTheNodeCount) {
  SolverOptions options;
  options.nodes = 2147483647;
  ASSERT_TRUE(validate(options));
  EXPECT_EQ("nodes = 2147483647 must be in [2, 10000]", *validate(options));
  EXPECT_THROW(makeForwardSolver(LimbModel{}, options), std::invalid_argument);
  options.nodes = kMaxSolverNodes;
  EXPECT_FALSE(validate(options));
}

// --nodes 2 once answered 0.28 m off the converged tip without a word.
TEST(ModelFlags, WarnsBelowTheNodeCountThatKeepsTheTipWithinAFiftiethOfAMillimetre) {
  ModelFlags flags;
  EXPECT_FALSE(flags.accuracyWarning());
  flags.nodes = kMinAccurateNodes;
  EXPECT_FALSE(flags.accuracyWarning());
  flags.nodes = kMinAccurateNodes - 1;
  ASSERT_TRUE(flags.accuracyWarning());
  EXPECT_EQ(0u, flags.accuracyWarning()->find("--nodes 21 is below 22"));
}

// The documented minimum holds: at kMinAccurateNodes the tip is within 0.05 mm of a 400-node grid.
TEST(ModelFlags, TheMinimumNodeCountIsAccurateToFiveHundredthsOfAMillimetre) {
  ModelFlags coarse, fine;
  coarse.nodes = kMinAccurateNodes;
  fine.nodes = 400;
  auto a = makeForwardSolver(coarse.model(), coarse.solverOptions());
  auto b = makeForwardSolver(fine.model(), fine.solverOptions());
  for (const Tensions& T : {Tensions(10, 0, 0, 0), Tensions(10, 10, 0, 0), Tensions(0, 10, 0, 5)}) {
    const RodSolution sa = a->solve(T), sb = b->solve(T);
    ASSERT_TRUE(sa.converged && sb.converged);
    EXPECT_LT((sa.tipPosition() - sb.tipPosition()).norm(), 0.05e-3) << T.transpose();
  }
}

// One rule for numbers outside the normal range in every tool (kt_ik rejected 1e-320, kt_forward accepted it).
TEST(ParseDouble, AcceptsSubnormalsRoundsTinyToZeroAndOverflowsToInfinity) {
  ASSERT_TRUE(kt_common::parseFiniteDouble("1e-320"));
  EXPECT_EQ(1e-320, *kt_common::parseFiniteDouble("1e-320"));
  EXPECT_EQ(0.0, *kt_common::parseFiniteDouble("1e-400"));
  EXPECT_FALSE(kt_common::parseFiniteDouble("1e400"));
  EXPECT_TRUE(std::isinf(*kt_common::parseDouble("1e400")));
  EXPECT_TRUE(std::isnan(*kt_common::parseDouble("nan")));
  EXPECT_FALSE(kt_common::parseDouble("1e-320x"));
  EXPECT_EQ(1e-320, parseTensionLine("1e-320 0 0 0", 10.0).tensions(0));
  EXPECT_EQ(TensionLine::Kind::kTensions, parseTensionLine("1e-320 0 0 0", 10.0).kind);
  EXPECT_EQ(TensionLine::Kind::kError, parseTensionLine("1e400 0 0 0", 10.0).kind);
  EXPECT_TRUE(parseForwardArgs({"--gravity", "1e-320"}).error.empty());
}

// ---- output ----

TEST(FormatPoint, PrintsAtLeastNineSignificantDigitsThatReadBack) {
  const Eigen::Vector3d p(0.542219371234567, -0.186123456789012, 1.23456789012345e-5);
  const std::string text = formatPoint(p);
  std::istringstream in(text);
  std::string token;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(in >> token);
    EXPECT_GE(significantDigits(token), 9) << token;
    EXPECT_NEAR(p(k), std::strtod(token.c_str(), nullptr), 1e-11 * std::abs(p(k)));
  }
  EXPECT_FALSE(in >> token);
}

TEST(RunForward, SkipsBadLinesReportsThemAndKeepsTheOrder) {
  ForwardOptions options;
  options.model.gravity = 0.0;
  std::istringstream in("0 0 0 0\n1 2 x 4\n\n# comment\n1 0 0 0\n-1 0 0 0\n0 0 0 1\n");
  std::ostringstream out, err;
  EXPECT_EQ(2, runForward(options, in, out, err));
  const auto printed = lines(out.str());
  ASSERT_EQ(3u, printed.size()) << out.str();
  EXPECT_LT((parsePoint(printed[0]) - Eigen::Vector3d(0.6, 0, 0)).norm(), 1e-12);
  EXPECT_GT(parsePoint(printed[1]).y(), 0.1);    // tendon 1 bends toward +y
  EXPECT_LT(parsePoint(printed[2]).z(), -0.01);  // tendon 4 toward -z
  EXPECT_EQ(
      "line 2: tension of tendon 3 ('x') is not a number\n"
      "line 6: tension of tendon 1 is negative (-1 N); tendons can only pull\n",
      err.str());
}

TEST(RunForward, AllGoodLinesExitZero) {
  ForwardOptions options;
  std::istringstream in("0 0 0 0\n2 0 0 0\n");
  std::ostringstream out, err;
  EXPECT_EQ(0, runForward(options, in, out, err));
  EXPECT_EQ(2u, lines(out.str()).size());
  EXPECT_TRUE(err.str().empty()) << err.str();
}

// ---- the built binary ----

TEST(KtForwardBinary, ExitsTwoAndPrintsTheGoodLinesInOrder) {
  const kt_common::ProcessResult run = runBinary("--gravity 0", "0 0 0 0\n1 2 3\n1 0 0 0\nnan 0 0 0\n0 0 11 0\n3 9 1 4\n");
  EXPECT_EQ(2, run.status);
  const auto printed = lines(run.out);
  ASSERT_EQ(3u, printed.size()) << run.out;
  EXPECT_NEAR(0.6, parsePoint(printed[0]).x(), 1e-12);
  EXPECT_NEAR(0.542219, parsePoint(printed[1]).x(), 5e-5);  // the worked examples, at the default node count
  EXPECT_NEAR(0.148502, parsePoint(printed[2]).x(), 5e-5);
  const auto errors = lines(run.err);
  ASSERT_EQ(3u, errors.size()) << run.err;
  EXPECT_EQ("line 2: expected 4 tensions \"T1 T2 T3 T4\", got 3 fields", errors[0]);
  EXPECT_EQ(0u, errors[1].rfind("line 4: tension of tendon 1 is not finite", 0)) << errors[1];
  EXPECT_EQ(0u, errors[2].rfind("line 5: tension of tendon 3 is 11 N, above the maximum", 0)) << errors[2];
}

// The worked examples of shared/spec/limb_model_examples.md (given to 1e-6 m): to 2e-6 m on a fine grid (--nodes 97,
// as the model's own test of them), and within the specified discretisation tolerance (0.05 mm of a 4x finer
// grid) at the default node count.
TEST(KtForwardBinary, ReproducesTheWorkedExamplesOfTheSpecification) {
  struct Example {
    const char* flags;
    const char* tensions;
    Eigen::Vector3d tip;
  };
  const Example examples[] = {
      {"--gravity 0", "0 0 0 0", {0.600000, 0.000000, 0.000000}},
      {"", "0 0 0 0", {0.600000, 0.000000, 0.000000}},
      {"--gravity 0", "1 0 0 0", {0.542219, 0.186123, 0.000000}},
      {"--gravity 0", "3 9 1 4", {0.148502, 0.069479, 0.173676}},
      {"", "5 0 0 0", {0.218919, 0.206481, 0.000000}},
      {"", "3 9 1 4", {0.212507, 0.070823, 0.177037}},
      {"--fluid-density 1000 --gravity 9.81", "3 9 1 4", {0.212507, 0.070823, 0.177037}},
  };
  for (const auto& [grid, tolerance] : {std::pair<std::string, double>{" --nodes 97", 2e-6}, {"", 5e-5}}) {
    for (const Example& example : examples) {
      const std::string flags = example.flags + grid;
      const kt_common::ProcessResult run = runBinary(flags, std::string(example.tensions) + "\n");
      EXPECT_EQ(0, run.status) << flags << " / " << example.tensions << ": " << run.err;
      const auto printed = lines(run.out);
      ASSERT_EQ(1u, printed.size()) << run.out;
      const Eigen::Vector3d tip = parsePoint(printed[0]);
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(example.tip(k), tip(k), tolerance) << flags << " / " << example.tensions << ": " << printed[0];
      }
    }
  }
}

TEST(KtForwardBinary, PrintsAtLeastNineSignificantDigits) {
  const kt_common::ProcessResult run = runBinary("", "3 9 1 4\n");
  ASSERT_EQ(0, run.status) << run.err;
  std::istringstream in(run.out);
  std::string token;
  int count = 0;
  while (in >> token) {
    EXPECT_GE(significantDigits(token), 9) << token;
    ++count;
  }
  EXPECT_EQ(3, count);
}

TEST(KtForwardBinary, GravityZeroDiffersFromTheDefault) {
  const kt_common::ProcessResult off = runBinary("--gravity 0", "3 9 1 4\n");
  const kt_common::ProcessResult on = runBinary("", "3 9 1 4\n");
  ASSERT_EQ(0, off.status) << off.err;
  ASSERT_EQ(0, on.status) << on.err;
  EXPECT_GT((parsePoint(lines(off.out).at(0)) - parsePoint(lines(on.out).at(0))).norm(), 0.01);
}

// Tendon friction: the friction state goes from line to line, so 3 N reached from below (pulled) and from above
// (released) are two shapes; without friction they are one, and repeating a line keeps its direction.
TEST(KtForwardBinary, TendonFrictionCarriesTheSlidingDirectionFromLineToLine) {
  const char* input = "0 0 0 0\n3 0 0 0\n5 0 0 0\n3 0 0 0\n3 0 0 0\n";
  const kt_common::ProcessResult with = runBinary("--tendon-friction 0.2", input);
  const kt_common::ProcessResult without = runBinary("--tendon-friction 0", input);
  ASSERT_EQ(0, with.status) << with.err;
  ASSERT_EQ(0, without.status) << without.err;
  const auto a = lines(with.out);
  const auto b = lines(without.out);
  ASSERT_EQ(5u, a.size());
  ASSERT_EQ(5u, b.size());
  EXPECT_LT(parsePoint(a[3]).x(), parsePoint(a[1]).x() - 1e-3);  // released bends further than pulled
  EXPECT_LT((parsePoint(a[4]) - parsePoint(a[3])).norm(), 1e-8);
  EXPECT_LT((parsePoint(b[3]) - parsePoint(b[1])).norm(), 1e-8);
}

TEST(KtForwardBinary, BackbonePrintsEveryNodeThenAnEmptyLine) {
  const kt_common::ProcessResult tip = runBinary("--nodes 11", "1 0 0 0\n0 0 2 1\n");
  const kt_common::ProcessResult backbone = runBinary("--nodes 11 --backbone", "1 0 0 0\nbad\n0 0 2 1\n");
  ASSERT_EQ(0, tip.status) << tip.err;
  EXPECT_EQ(2, backbone.status);
  const auto tips = lines(tip.out);
  const auto printed = lines(backbone.out);
  ASSERT_EQ(2u * 12u, printed.size()) << backbone.out;
  for (int block = 0; block < 2; ++block) {
    const std::size_t first = 12u * static_cast<std::size_t>(block);
    EXPECT_LT(parsePoint(printed[first]).norm(), 1e-15);  // node 0: the base centre
    for (std::size_t k = first; k < first + 11; ++k) EXPECT_FALSE(printed[k].empty());
    EXPECT_EQ(tips.at(static_cast<std::size_t>(block)), printed[first + 10]);  // node 10: the tip
    EXPECT_TRUE(printed[first + 11].empty());
  }
  // After the warning about the coarse grid.
  const std::string line_error = "line 2: expected 4 tensions \"T1 T2 T3 T4\", got 1 field\n";
  EXPECT_EQ(backbone.err.size() - line_error.size(), backbone.err.rfind(line_error)) << backbone.err;
}

TEST(KtForwardBinary, ReportsASolverFailureAsALineError) {
  // 40 N of co-contraction compresses the soft tip beyond the range of the linear extensible law.
  const kt_common::ProcessResult run = runBinary("--extensible --gravity 0", "1 0 0 0\n10 10 10 10\n0 1 0 0\n");
  EXPECT_EQ(2, run.status);
  EXPECT_EQ(2u, lines(run.out).size()) << run.out;
  EXPECT_EQ(0u, run.err.rfind("line 2: extensible law out of range", 0)) << run.err;
}

TEST(KtForwardBinary, RaisingMaxTensionAcceptsLargerTensions) {
  EXPECT_EQ(2, runBinary("", "12 0 0 0\n").status);
  const kt_common::ProcessResult run = runBinary("--max-tension 15", "12 0 0 0\n");
  EXPECT_EQ(0, run.status) << run.err;
  EXPECT_EQ(1u, lines(run.out).size());
}

TEST(KtForwardBinary, ACoarseGridWarnsAndAHugeOneIsAUsageError) {
  const kt_common::ProcessResult coarse = runBinary("--nodes 2", "1 1 1 1\n");
  EXPECT_EQ(0, coarse.status);
  EXPECT_EQ(1u, lines(coarse.out).size());
  EXPECT_NE(std::string::npos, coarse.err.find("warning: --nodes 2 is below 22")) << coarse.err;
  const kt_common::ProcessResult huge = runBinary("--nodes 2147483647", "1 1 1 1\n");
  EXPECT_EQ(1, huge.status);
  EXPECT_NE(std::string::npos, huge.err.find("not an integer in [2, 10000]")) << huge.err;
  const kt_common::ProcessResult subnormal = runBinary("", "1e-320 0 0 0\n");
  EXPECT_EQ(0, subnormal.status) << subnormal.err;
  EXPECT_EQ("", subnormal.err);
}

TEST(KtForwardBinary, UsageErrorsExitOneBeforeReadingInput) {
  for (const char* flags : {"--frobnicate", "--nodes 1", "--gravity", "--gravity -1", "--fluid-density 1e308",
                            "--nodes 2147483647", "extra"}) {
    const kt_common::ProcessResult run = runBinary(flags, "0 0 0 0\n");
    EXPECT_EQ(1, run.status) << flags;
    EXPECT_TRUE(run.out.empty()) << flags;
    EXPECT_NE(std::string::npos, run.err.find("--help")) << flags << ": " << run.err;
  }
  const kt_common::ProcessResult help = runBinary("--help", "");
  EXPECT_EQ(0, help.status);
  EXPECT_EQ(0u, help.out.rfind("usage: ", 0)) << help.out;
  for (const char* flag : {"--fluid-density", "--gravity", "--nodes", "--extensible", "--backbone", "--max-tension",
                           "--tendon-friction"}) {
    EXPECT_NE(std::string::npos, help.out.find(flag)) << flag;
  }
}

// ---- the limb file (--limb FILE) ----

namespace {

// A limb file in a fresh temporary folder; removed with the folder.
class LimbFileFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/test_forward_cli.XXXXXX";
    ASSERT_NE(nullptr, mkdtemp(pattern));
    dir_ = pattern;
  }
  void TearDown() override { kt_common::runProcess("rm -rf '" + dir_ + "'", ""); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  std::string dir_;
};

}  // namespace

TEST_F(LimbFileFixture, TheFileReplacesTheDefaultsAndTheFlagsReplaceTheFileInAnyOrder) {
  const std::string stiff =
      write("stiff.yaml", "material:\n  youngs_modulus: 87500.0\nenvironment:\n  gravity: 5.0\nsolver:\n  nodes: 30\n");
  for (const std::vector<std::string>& order : {std::vector<std::string>{"--limb", stiff, "--gravity", "0"},
                                                std::vector<std::string>{"--gravity=0", "--limb=" + stiff}}) {
    const ForwardArgs args = parseForwardArgs(order);
    ASSERT_TRUE(args.error.empty()) << args.error;
    const LimbFile limb = args.options.model.effectiveLimb();
    EXPECT_EQ(87500.0, limb.model.material.youngs_modulus);
    EXPECT_EQ(0.0, limb.model.environment.gravity);  // the flag, not the file's 5
    EXPECT_EQ(30, limb.solver.nodes);
    EXPECT_EQ(stiff, args.options.model.limb_path);
  }
}

TEST_F(LimbFileFixture, ABadFileIsAUsageErrorWithTheFilesMessage) {
  const std::string typo = write("typo.yaml", "material:\n  youngs_modulu: 87500.0\n");
  EXPECT_EQ(typo +
                ": material/youngs_modulu: unknown key (a typo? the keys are listed in "
                "kt_cosserat_sim/docs/limb_file.md) (line 2)",
            parseForwardArgs({"--limb", typo}).error);
  EXPECT_EQ("--limb needs a limb file", parseForwardArgs({"--limb"}).error);
  const std::string good = write("good.yaml", "");
  EXPECT_EQ("--limb given twice ('" + good + "' and 'b')", parseForwardArgs({"--limb", good, "--limb", "b"}).error);
  // The flags' limits still hold over a valid file; a file's own value outside them is the file's business.
  EXPECT_NE(std::string::npos, parseForwardArgs({"--limb", good, "--gravity", "500"}).error.find("--gravity 500"));

  const kt_common::ProcessResult run = runBinary("--limb '" + typo + "'", "1 0 0 0\n");
  EXPECT_EQ(1, run.status);
  EXPECT_TRUE(run.out.empty()) << run.out;
  EXPECT_NE(std::string::npos, run.err.find(typo + ": material/youngs_modulu: unknown key")) << run.err;
  const kt_common::ProcessResult invalid =
      runBinary("--limb '" + write("soft.yaml", "material:\n  youngs_modulus: -1.0\n") + "'", "");
  EXPECT_EQ(1, invalid.status);
  EXPECT_NE(std::string::npos, invalid.err.find("invalid limb: youngs_modulus = -1 must be positive")) << invalid.err;
  EXPECT_EQ(1, runBinary("--limb '" + dir_ + "'", "").status);  // a folder
  const std::string shooting = write("shooting.yaml", "solver:\n  method: shooting\n");
  EXPECT_NE(std::string::npos,
            parseForwardArgs({"--limb", shooting, "--extensible"}).error.find("inextensible axial law only"));
  EXPECT_NE(std::string::npos, parseForwardArgs({"--limb", shooting, "--tendon-friction", "0.2"})
                                   .error.find("shooting implements frictionless tendons only"));
}

// A limb 25 % stiffer bends less: kt_forward --limb gives the library's tip for that limb, digit for digit.
TEST_F(LimbFileFixture, AStifferLimbFileMovesTheTipAsTheLibrarySays) {
  const std::string stiff = write("stiff.yaml", "material:\n  youngs_modulus: 87500.0\n");
  const kt_common::ProcessResult base = runBinary("", "5 0 0 0\n");
  const kt_common::ProcessResult run = runBinary("--limb '" + stiff + "'", "5 0 0 0\n");
  ASSERT_EQ(0, run.status) << run.err;
  ASSERT_EQ(0, base.status) << base.err;
  LimbModel model;
  model.material.youngs_modulus = 87500.0;
  const RodSolution expected = makeForwardSolver(model, SolverOptions{})->solve(Tensions(5, 0, 0, 0));
  ASSERT_TRUE(expected.converged);
  EXPECT_EQ(formatPoint(expected.tipPosition()), lines(run.out).at(0));
  EXPECT_GT((parsePoint(lines(run.out).at(0)) - parsePoint(lines(base.out).at(0))).norm(), 1e-3);
}

TEST_F(LimbFileFixture, PrintLimbWritesTheEffectiveLimbFile) {
  const std::string stiff = write("stiff.yaml", "material:\n  youngs_modulus: 87500.0\n");
  const kt_common::ProcessResult printed = runBinary("--limb '" + stiff + "' --extensible --print-limb", "");
  ASSERT_EQ(0, printed.status) << printed.err;
  const LimbFile limb = parseLimbYaml(printed.out, "printed");
  EXPECT_EQ(87500.0, limb.model.material.youngs_modulus);
  EXPECT_EQ(AxialLaw::kExtensible, limb.model.axial_law);
  EXPECT_EQ(toLimbYaml(LimbFile{}), runBinary("--print-limb", "").out);
  EXPECT_NE(std::string::npos, runBinary("--help", "").out.find("--limb FILE"));
}

// Limb files that passed validation and then hung kt_forward or made gravity vanish: refused (exit 1, nothing read)
// or, for a direction of any finite length, the same answer as its unit vector; a good file afterwards as usual.
TEST_F(LimbFileFixture, ABadSolverOrGravityDirectionNeverHangsNorSilentlyDropsGravity) {
  // `timeout`: a regression fails here instead of hanging the suite.
  const kt_common::ProcessResult endless =
      kt_common::runProcess(std::string("timeout 600 '") + KT_FORWARD_BINARY + "' --limb '" +
                     write("endless.yaml", "solver: {tolerance: 1.0e-300, max_iterations: 2147483647}\n") + "'",
                 "1 0 0 0\n");
  EXPECT_EQ(1, endless.status);
  EXPECT_TRUE(endless.out.empty()) << endless.out;
  EXPECT_NE(std::string::npos, endless.err.find("solver: tolerance = 1e-300 must be in [1e-12, 0.001] N m"))
      << endless.err;
  const kt_common::ProcessResult twice = runBinary(
      "--limb '" + write("twice.yaml", "geometry:\n  length: 0.6\ngeometry:\n  tendon_offset_tip: 0.003\n") + "'",
      "1 0 0 0\n");
  EXPECT_EQ(1, twice.status);
  EXPECT_NE(std::string::npos, twice.err.find("geometry: duplicate section")) << twice.err;

  const kt_common::ProcessResult unit = runBinary("", "3 0 1 0\n");
  ASSERT_EQ(0, unit.status) << unit.err;
  const kt_common::ProcessResult huge = runBinary(
      "--limb '" + write("huge.yaml", "environment:\n  gravity_direction: [1.0e+300, 0, 0]\n") + "'", "3 0 1 0\n");
  ASSERT_EQ(0, huge.status) << huge.err;
  EXPECT_EQ(unit.out, huge.out);
  const kt_common::ProcessResult weightless = runBinary("--gravity 0", "3 0 1 0\n");
  EXPECT_GT((parsePoint(lines(huge.out).at(0)) - parsePoint(lines(weightless.out).at(0))).norm(), 1e-3)
      << "gravity must still act";
}
