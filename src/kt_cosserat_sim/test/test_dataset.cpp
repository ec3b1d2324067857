// kt_dataset: the tension protocols (the paper's iid one as it was, walk, point_to_point, reversal, mixture), the
// seeded split, thread-count independence, the Table I statistics on a
// hand-computed set, the HDF5 layout, and a small run of the built binary read back.
#include "kt_cosserat_sim/dataset.hpp"
#include "kt_cosserat_sim/dataset_cli.hpp"
#include "kt_cosserat_sim/dataset_hdf5.hpp"
#include "kt_common/testing/run_process.hpp"
#include "table_one.hpp"

#include <gtest/gtest.h>
#include <H5Cpp.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numeric>
#include <random>
#include <set>
#include <sstream>

using namespace kt_cosserat_sim;
using namespace kt_cosserat_sim::cli;

#if defined(__SANITIZE_ADDRESS__)
// libhdf5 asks malloc for sizes it read from a damaged file before checking them against the file's end (a local
// heap of 8 EiB). Outside the sanitizer such a request fails, or only reserves address space before the read past
// the end fails, and libhdf5 reports an error; under it (tools/sanitize.sh) malloc returns NULL likewise instead of
// aborting. A C++ allocation that fails (operator new) still aborts.
extern "C" const char* __asan_default_options() { return "allocator_may_return_null=1"; }
#endif

namespace {

std::string temporaryDirectory() {
  char directory[] = "/tmp/test_dataset.XXXXXX";
  EXPECT_NE(nullptr, mkdtemp(directory));
  return directory;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

DatasetConfig smallConfig() {
  DatasetConfig config;
  config.episodes = 6;
  config.steps = 25;
  config.seed = 99;
  return config;
}

template <typename T>
bool bitwiseEqual(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

std::string stringAttribute(const H5::H5Object& object, const char* name) {
  H5::Attribute attribute = object.openAttribute(name);
  std::string value;
  attribute.read(attribute.getStrType(), value);
  return value;
}

}  // namespace

// ---- random protocol ----

TEST(EpisodeTensions, UniformStartsAtRestAndStaysInRange) {
  DatasetConfig config;
  config.steps = 200;
  double sum = 0.0;
  int count = 0;
  for (int e = 0; e < 20; ++e) {
    const auto tensions = episodeTensions(config, e);
    ASSERT_EQ(200u, tensions.size());
    EXPECT_EQ(Tensions::Zero(), tensions[0]);
    for (std::size_t s = 1; s < tensions.size(); ++s) {
      for (int i = 0; i < 4; ++i) {
        EXPECT_GE(tensions[s](i), 0.0);
        EXPECT_LE(tensions[s](i), 10.0);
        sum += tensions[s](i);
        ++count;
      }
    }
  }
  EXPECT_NEAR(5.0, sum / count, 0.15);  // 15920 draws: standard error 0.023
  EXPECT_NE(episodeTensions(config, 0)[1], episodeTensions(config, 1)[1]);
  EXPECT_EQ(episodeTensions(config, 3), episodeTensions(config, 3));
}

TEST(EpisodeTensions, WalkMovesInSmallStepsWithinBounds) {
  DatasetConfig config;
  config.mode = TensionMode::kWalk;
  config.shape.walk_step_min = config.shape.walk_step_max = 0.2;
  const auto tensions = episodeTensions(config, 0);
  EXPECT_EQ(Tensions::Zero(), tensions[0]);
  double largest = 0.0;
  for (std::size_t s = 1; s < tensions.size(); ++s) {
    EXPECT_GE(tensions[s].minCoeff(), 0.0);
    EXPECT_LE(tensions[s].maxCoeff(), 10.0);
    largest = std::max(largest, (tensions[s] - tensions[s - 1]).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(largest, 6 * 0.2);
  EXPECT_GT(largest, 0.1);
}

namespace {

// FNV-1a of the tensions of episodes 0..4 of 40 steps, seed 7, in (episode, step, tendon) order.
std::uint64_t tensionHash(const DatasetConfig& config) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (int e = 0; e < 5; ++e) {
    for (const Tensions& T : episodeTensions(config, e)) {
      const auto* bytes = reinterpret_cast<const unsigned char*>(T.data());
      for (std::size_t b = 0; b < sizeof(double) * 4; ++b) hash = (hash ^ bytes[b]) * 0x100000001b3ull;
    }
  }
  return hash;
}

DatasetConfig trajectoryConfig(TensionMode mode) {
  DatasetConfig config;
  config.mode = mode;
  config.steps = 200;
  config.seed = 21;
  return config;
}

}  // namespace

// The hashes are of kt_dataset at commit 5de1d77, before the trajectory modes (its episodeTensions, copied into a
// program of its own): the paper's protocol and the walk of one fixed step give the same bits as then.
TEST(EpisodeTensions, IidAndTheFixedStepWalkAreTheFormerProtocols) {
  DatasetConfig config;
  config.steps = 40;
  config.seed = 7;
  EXPECT_EQ(0xfbc7d57e24aa2b55ull, tensionHash(config));
  EXPECT_EQ(0x1.1eaa89d0c47a4p+3, episodeTensions(config, 0)[1](0));
  config.mode = TensionMode::kWalk;
  config.shape.walk_step_min = config.shape.walk_step_max = 0.5;
  EXPECT_EQ(0xa59f90adcc144137ull, tensionHash(config));
  EXPECT_EQ(0x1.4405cfa72aa0bp+1, episodeTensions(config, 4)[39](3));
  EXPECT_EQ(TensionMode::kIid, parseTensionMode("uniform"));  // the former name
}

// walk: each episode its own increment scale in [0.1, 1] N (log-uniform), increments of that scale (bounded,
// except where reflected at 0 or 10 N), and tensions strongly correlated from step to step (iid ones are not).
TEST(EpisodeTensions, WalkHasBoundedCorrelatedStepsOfAnEpisodeScale) {
  const DatasetConfig config = trajectoryConfig(TensionMode::kWalk);
  double smallest = 1.0, largest = 0.0;
  for (int e = 0; e < 100; ++e) {
    const double sigma = walkStep(config, e);
    ASSERT_GE(sigma, 0.1);
    ASSERT_LE(sigma, 1.0);
    smallest = std::min(smallest, sigma);
    largest = std::max(largest, sigma);
    const auto tensions = episodeTensions(config, e);
    double squares = 0.0;
    int count = 0;
    for (std::size_t s = 1; s < tensions.size(); ++s) {
      for (int i = 0; i < 4; ++i) {
        const double before = tensions[s - 1](i), now = tensions[s](i);
        ASSERT_GE(now, 0.0);
        ASSERT_LE(now, 10.0);
        if (before > 6 * sigma && before < 10.0 - 6 * sigma && now > 0.0 && now < 10.0) {
          EXPECT_LE(std::abs(now - before), 6 * sigma) << "episode " << e << " step " << s;
          squares += (now - before) * (now - before);
          ++count;
        }
      }
    }
    if (count > 300) {
      EXPECT_NEAR(sigma, std::sqrt(squares / count), 0.15 * sigma) << "episode " << e;
    }
  }
  EXPECT_LT(smallest, 0.15);
  EXPECT_GT(largest, 0.7);
  // Lag-1 correlation of the tensions over the episodes, against the iid protocol's.
  const auto correlation = [](const DatasetConfig& c) {
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    int n = 0;
    for (int e = 0; e < 50; ++e) {
      const auto tensions = episodeTensions(c, e);
      for (std::size_t s = 2; s < tensions.size(); ++s) {
        for (int i = 0; i < 4; ++i) {
          const double x = tensions[s - 1](i), y = tensions[s](i);
          sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y, ++n;
        }
      }
    }
    return (sxy / n - sx / n * sy / n) / std::sqrt((sxx / n - sx / n * sx / n) * (syy / n - sy / n * sy / n));
  };
  EXPECT_GT(correlation(config), 0.95);
  EXPECT_LT(std::abs(correlation(trajectoryConfig(TensionMode::kIid))), 0.05);
}

// point_to_point: runs of moving steps (the ramps, 5-30 steps, minimum jerk: every tendon monotone, starting and
// ending slowly) alternate with runs of identical steps (the dwell, 1-20 steps after the step that reaches the
// set-point).
TEST(EpisodeTensions, PointToPointRampsSmoothlyAndDwellsOnTheSetPoint) {
  const DatasetConfig config = trajectoryConfig(TensionMode::kPointToPoint);
  int ramps = 0;
  for (int e = 0; e < 40; ++e) {
    const auto tensions = episodeTensions(config, e);
    std::size_t s = 1;
    while (s < tensions.size()) {
      const std::size_t start = s;
      while (s < tensions.size() && tensions[s] != tensions[s - 1]) ++s;
      const std::size_t ramp_end = s;  // first step equal to its predecessor, or the end
      while (s < tensions.size() && tensions[s] == tensions[s - 1]) ++s;
      const std::size_t length = ramp_end - start, dwell = s - ramp_end;
      if (s == tensions.size()) break;  // the last move or dwell is cut by the episode's end
      ++ramps;
      EXPECT_GE(length, 5u) << "episode " << e << " step " << start;
      EXPECT_LE(length, 30u) << "episode " << e << " step " << start;
      EXPECT_GE(dwell, 1u);
      EXPECT_LE(dwell, 20u);
      double first = 0.0, last = 0.0, peak = 0.0;
      for (std::size_t k = start; k < ramp_end; ++k) {
        const Tensions step = tensions[k] - tensions[k - 1];
        const Tensions whole = tensions[ramp_end - 1] - tensions[start - 1];
        for (int i = 0; i < 4; ++i) EXPECT_GE(step(i) * whole(i), -1e-24) << "not monotone: episode " << e;
        peak = std::max(peak, step.norm());
        if (k == start) first = step.norm();
        last = step.norm();
      }
      EXPECT_LE(first, 0.2 * peak);
      EXPECT_LE(last, 0.2 * peak);
      EXPECT_GE(tensions[ramp_end - 1].minCoeff(), 0.0);
      EXPECT_LE(tensions[ramp_end - 1].maxCoeff(), 10.0);
    }
  }
  EXPECT_GT(ramps, 200);
  EXPECT_DOUBLE_EQ(0.0, minimumJerk(0.0));
  EXPECT_EQ(1.0, minimumJerk(1.0));
  EXPECT_DOUBLE_EQ(0.5, minimumJerk(0.5));
}

// reversal: the episode returns to rest (all zero) again and again; between two rests every tendon rises and then
// falls (never rises again), some by a subset moving together, some by an antagonistic pair swapped.
TEST(EpisodeTensions, ReversalRampsUpThenBackDown) {
  const DatasetConfig config = trajectoryConfig(TensionMode::kReversal);
  int cycles = 0, swaps = 0, together = 0;
  for (int e = 0; e < 40; ++e) {
    const auto tensions = episodeTensions(config, e);
    std::vector<std::size_t> rests;
    for (std::size_t s = 0; s < tensions.size(); ++s) {
      if ((tensions[s].array() == 0.0).all()) rests.push_back(s);
    }
    for (std::size_t j = 1; j < rests.size(); ++j) {  // the cycle from rest rests[j - 1] to rest rests[j]
      ++cycles;
      std::vector<int> moving;
      std::array<std::size_t, 4> peak_step{};
      for (int i = 0; i < 4; ++i) {
        bool falling = false;
        double top = 0.0;
        for (std::size_t k = rests[j - 1] + 1; k <= rests[j]; ++k) {
          const double change = tensions[k](i) - tensions[k - 1](i);
          EXPECT_FALSE(falling && change > 0.0) << "tendon " << i + 1 << " rises again: episode " << e << " step " << k;
          falling = falling || change < 0.0;
          if (tensions[k](i) > top) top = tensions[k](i), peak_step[static_cast<std::size_t>(i)] = k;
        }
        if (top > 0.0) {
          moving.push_back(i);
          EXPECT_GE(top, 2.0 - 1e-9);  // reversal_peak_min 0.2 of 10 N
        }
      }
      ASSERT_FALSE(moving.empty());
      const bool peaks_apart = moving.size() == 2 && peak_step[static_cast<std::size_t>(moving[0])] !=
                                                         peak_step[static_cast<std::size_t>(moving[1])];
      if (peaks_apart) {
        ++swaps;
        EXPECT_EQ(moving[0] + 2, moving[1]) << "a swap of tendons that do not face each other: episode " << e;
      }
      together += moving.size() >= 3 ? 1 : 0;
    }
  }
  EXPECT_GT(cycles, 100);
  EXPECT_GT(swaps, 10);
  EXPECT_GT(together, 10);
}

// mixture: the four protocols in shares of 25 % (2000 episodes: a standard error of 1 %), each episode the same as
// that episode of a run of its own protocol.
TEST(EpisodeTensions, MixtureDrawsEachProtocolInItsShare) {
  DatasetConfig config = trajectoryConfig(TensionMode::kMixture);
  std::array<int, 4> counts{};
  for (int e = 0; e < 2000; ++e) {
    const TensionMode mode = episodeMode(config, e);
    ASSERT_NE(TensionMode::kMixture, mode);
    ++counts[static_cast<std::size_t>(mode)];
  }
  for (int count : counts) EXPECT_NEAR(0.25, count / 2000.0, 0.04);
  for (int e = 0; e < 12; ++e) {
    DatasetConfig single = config;
    single.mode = episodeMode(config, e);
    EXPECT_EQ(episodeTensions(single, e), episodeTensions(config, e)) << "episode " << e;
  }
  config.seed = 22;
  int changed = 0;
  for (int e = 0; e < 20; ++e)
    changed += episodeMode(config, e) != episodeMode(trajectoryConfig(TensionMode::kMixture), e);
  EXPECT_GT(changed, 5);
}

TEST(ReflectInto, FoldsIntoTheInterval) {
  EXPECT_DOUBLE_EQ(3.0, reflectInto(3.0, 10.0));
  EXPECT_DOUBLE_EQ(0.5, reflectInto(-0.5, 10.0));
  EXPECT_DOUBLE_EQ(9.0, reflectInto(11.0, 10.0));
  EXPECT_DOUBLE_EQ(1.0, reflectInto(21.0, 10.0));
  EXPECT_DOUBLE_EQ(10.0, reflectInto(10.0, 10.0));
}

TEST(AssignSplit, PutsTwentyPercentInTheTestSplitBySeededShuffle) {
  const auto split = assignSplit(1000, 0.2, 5);
  EXPECT_EQ(200, std::accumulate(split.begin(), split.end(), 0));
  EXPECT_EQ(split, assignSplit(1000, 0.2, 5));
  EXPECT_NE(split, assignSplit(1000, 0.2, 6));
  const auto small = assignSplit(5, 0.2, 5);
  EXPECT_EQ(1, std::accumulate(small.begin(), small.end(), 0));
  // Not simply the last episodes.
  EXPECT_LT(std::accumulate(split.begin() + 800, split.end(), 0), 200);
}

// ---- generation ----

TEST(GenerateDataset, IsIndependentOfTheThreadCount) {
  DatasetConfig config = smallConfig();
  config.threads = 1;
  const Dataset one = generateDataset(config);
  config.threads = 2;
  const Dataset two = generateDataset(config);
  config.threads = 4;
  const Dataset four = generateDataset(config);
  for (const Dataset* other : {&two, &four}) {
    EXPECT_TRUE(bitwiseEqual(one.tensions, other->tensions));
    EXPECT_TRUE(bitwiseEqual(one.tip_position, other->tip_position));
    EXPECT_TRUE(bitwiseEqual(one.converged, other->converged));
    EXPECT_TRUE(bitwiseEqual(one.iterations, other->iterations));
    EXPECT_TRUE(bitwiseEqual(one.split, other->split));
  }
  config.seed = 100;
  EXPECT_FALSE(bitwiseEqual(one.tensions, generateDataset(config).tensions));
}

TEST(GenerateDataset, TrajectoryModesAreIndependentOfTheThreadCount) {
  DatasetConfig config = smallConfig();
  config.mode = TensionMode::kMixture;
  config.episodes = 8;
  config.seed = 1;  // its first 8 episodes hold all four protocols (seed 99's only two)
  config.threads = 1;
  const Dataset one = generateDataset(config);
  config.threads = 3;
  const Dataset three = generateDataset(config);
  EXPECT_TRUE(bitwiseEqual(one.tensions, three.tensions));
  EXPECT_TRUE(bitwiseEqual(one.tip_position, three.tip_position));
  EXPECT_TRUE(bitwiseEqual(one.mode, three.mode));
  EXPECT_EQ(4u, std::set<std::uint8_t>(one.mode.begin(), one.mode.end()).size()) << "every protocol in the mixture";
  for (int e = 0; e < config.episodes; ++e) {
    EXPECT_EQ(static_cast<std::uint8_t>(episodeMode(config, e)), one.mode[static_cast<std::size_t>(e)]);
  }
  EXPECT_EQ(0u, one.failure_count);
}

// With tendon friction a solver carries the sliding directions from solve to solve, also from one episode to the
// next on a thread; each episode's data must still be its own: as from a fresh solver, whatever the thread count.
TEST(GenerateDataset, WithTendonFrictionEachEpisodeStartsAtRest) {
  DatasetConfig config = smallConfig();
  config.mode = TensionMode::kReversal;
  config.episodes = 4;
  config.steps = 30;
  config.model.tendon_friction = 0.2;
  config.threads = 1;
  const Dataset one = generateDataset(config);
  config.threads = 3;
  EXPECT_TRUE(bitwiseEqual(one.tip_position, generateDataset(config).tip_position));
  auto solver = makeForwardSolver(config.model.model(), config.model.solverOptions());
  const auto tensions = episodeTensions(config, 3);
  for (int s = 0; s < config.steps; ++s) {
    EXPECT_EQ(one.tip(3, s), solver->solve(tensions[static_cast<std::size_t>(s)]).tipPosition()) << "step " << s;
  }
  config.model.tendon_friction = 0.0;
  EXPECT_GT((generateDataset(config).tip(3, 29) - one.tip(3, 29)).norm(), 1e-6);  // friction changes the tips
}

TEST(GenerateDataset, FirstStepIsTheRestStateAndEveryStepIsSolved) {
  DatasetConfig config = smallConfig();
  const Dataset dataset = generateDataset(config);
  EXPECT_LT((dataset.rest_tip - Eigen::Vector3d(0.6, 0, 0)).norm(), 1e-12);
  for (int e = 0; e < dataset.episodes; ++e) {
    EXPECT_EQ(Tensions::Zero(), dataset.tension(e, 0));
    EXPECT_LT((dataset.tip(e, 0) - Eigen::Vector3d(0.6, 0, 0)).norm(), 1e-12);
    for (int s = 0; s < dataset.steps; ++s) {
      EXPECT_EQ(1, dataset.converged[dataset.stepIndex(e, s)]);
      EXPECT_LE(dataset.tip(e, s).norm(), 0.6 + 1e-9);  // inextensible: never farther than L from the base
    }
  }
  EXPECT_EQ(0u, dataset.failure_count);
}

TEST(GenerateDataset, MatchesSolvingTheEpisodeAlone) {
  DatasetConfig config = smallConfig();
  config.model.gravity = 0.0;
  const Dataset dataset = generateDataset(config);
  auto solver = makeForwardSolver(config.model.model(), config.model.solverOptions());
  const auto tensions = episodeTensions(config, 4);
  for (int s = 0; s < config.steps; ++s) {
    const RodSolution solution = solver->solve(tensions[static_cast<std::size_t>(s)]);
    EXPECT_LT((solution.tipPosition() - dataset.tip(4, s)).norm(), 1e-12);
  }
}

TEST(GenerateDataset, RecordsStepsTheSolverCannotSolve) {
  DatasetConfig config = smallConfig();
  config.model.extensible = true;  // co-contraction beyond ~20 N leaves the range of the linear axial law
  config.episodes = 2;
  config.steps = 40;
  const Dataset dataset = generateDataset(config);
  std::size_t failed = 0;
  for (std::uint8_t c : dataset.converged) failed += c ? 0 : 1;
  EXPECT_GT(failed, 0u);
  EXPECT_EQ(failed, dataset.failure_count);
  ASSERT_EQ(failed, dataset.failures.size());
  const StepFailure& first = dataset.failures.front();
  EXPECT_EQ(0, dataset.converged[dataset.stepIndex(first.episode, first.step)]);
  EXPECT_EQ(first.tensions, dataset.tension(first.episode, first.step));
  EXPECT_NE(std::string::npos, first.message.find("extensible law out of range")) << first.message;
}

// ---- Table I ----

TEST(TableOne, MatchesAHandComputedSet) {
  // Rest tip (0.6, 0, 0); |p| = 0.6, 0.5, 0.8; |p - rest| = 0, 0.5, 1.0.
  const std::vector<Eigen::Vector3d> tips = {{0.6, 0.0, 0.0}, {0.3, 0.4, 0.0}, {0.0, 0.0, 0.8}};
  const TableOne table = computeTableOne(tips, Eigen::Vector3d(0.6, 0.0, 0.0));
  EXPECT_EQ(3u, table.samples);
  struct Expected {
    double min, max, mean, std;
  };
  const Expected expected[] = {
      {0.0, 0.6, 0.3, std::sqrt(0.06)},                               // x
      {0.0, 0.4, 0.4 / 3.0, std::sqrt(0.32 / 9.0)},                   // y
      {0.0, 0.8, 0.8 / 3.0, std::sqrt(1.28 / 9.0)},                   // z
      {0.5, 0.8, 1.9 / 3.0, std::sqrt((0.01 + 0.16 + 0.25) / 27.0)},  // distance from base
      {0.0, 1.0, 0.5, std::sqrt(0.5 / 3.0)},                          // distance from rest
  };
  for (int c = 0; c < TableOne::kColumns; ++c) {
    const ColumnStatistics& stats = table.columns[static_cast<std::size_t>(c)];
    EXPECT_NEAR(expected[c].min, stats.min, 1e-15) << c;
    EXPECT_NEAR(expected[c].max, stats.max, 1e-15) << c;
    EXPECT_NEAR(expected[c].mean, stats.mean, 1e-15) << c;
    EXPECT_NEAR(expected[c].std, stats.std, 1e-15) << c;
  }
  const std::string text = formatTableOne(table);
  EXPECT_NE(std::string::npos,
            text.find("| Metric | x-coord. | y-coord. | z-coord. | dist. from base | dist. from rest |"))
      << text;
  EXPECT_NE(std::string::npos,
            text.find("| Min.   |      0.0 |      0.0 |      0.0 |           500.0 |             0.0 |"))
      << text;
  EXPECT_NE(std::string::npos,
            text.find("| Max.   |    600.0 |    400.0 |    800.0 |           800.0 |          1000.0 |"))
      << text;
  EXPECT_NE(std::string::npos,
            text.find("| Mean   |    300.0 |    133.3 |    266.7 |           633.3 |           500.0 |"))
      << text;
  EXPECT_NE(std::string::npos,
            text.find("| STD    |    244.9 |    188.6 |    377.1 |           124.7 |           408.2 |"))
      << text;
}

TEST(TableOne, UsesTheConvergedStepsOfTheChosenSplit) {
  Dataset dataset;
  dataset.episodes = 2;
  dataset.steps = 2;
  dataset.tip_position = {0.6, 0, 0, /**/ 0.1, 0.2, 0.3, /**/ 0.5, 0, 0, /**/ 0.4, 0, 0};
  dataset.converged = {1, 0, 1, 1};
  dataset.split = {0, 1};
  const auto train = selectTips(dataset, SplitSelection::kTrain);
  ASSERT_EQ(1u, train.size());
  EXPECT_EQ(Eigen::Vector3d(0.6, 0, 0), train[0]);
  EXPECT_EQ(2u, selectTips(dataset, SplitSelection::kTest).size());
  EXPECT_EQ(3u, selectTips(dataset, SplitSelection::kAll).size());
}

TEST(TableOne, PrintsNoNegativeZero) {
  const TableOne table = computeTableOne({{0.6, -1e-6, 1e-6}, {0.6, -2e-6, 0}}, Eigen::Vector3d(0.6, 0, 0));
  EXPECT_EQ(std::string::npos, formatTableOne(table).find("-0.0")) << formatTableOne(table);
}

// ---- command line ----

TEST(ParseDatasetArgs, DefaultsAndFlags) {
  DatasetArgs args = parseDatasetArgs({});
  ASSERT_TRUE(args.error.empty()) << args.error;
  EXPECT_EQ(1000, args.options.config.episodes);
  EXPECT_EQ(200, args.options.config.steps);
  EXPECT_EQ(2, args.options.config.threads);
  EXPECT_EQ(TensionMode::kIid, args.options.config.mode);
  EXPECT_DOUBLE_EQ(9.81, args.options.config.model.model().environment.gravity);

  args = parseDatasetArgs({"--episodes", "7", "--seed=123", "--mode", "walk", "--step", "0.25", "--threads", "3",
                           "--out", "x.h5", "--gravity", "0", "--quiet"});
  ASSERT_TRUE(args.error.empty()) << args.error;
  EXPECT_EQ(7, args.options.config.episodes);
  EXPECT_EQ(123u, args.options.config.seed);
  EXPECT_EQ(TensionMode::kWalk, args.options.config.mode);
  EXPECT_DOUBLE_EQ(0.25, args.options.config.shape.walk_step_min);
  EXPECT_DOUBLE_EQ(0.25, args.options.config.shape.walk_step_max);
  EXPECT_EQ(3, args.options.config.threads);
  EXPECT_EQ("x.h5", args.options.out);
  EXPECT_DOUBLE_EQ(0.0, args.options.config.model.model().environment.gravity);
  EXPECT_TRUE(args.options.quiet);

  EXPECT_EQ("--step and --step-range apply to --mode walk and mixture only", parseDatasetArgs({"--step", "0.3"}).error);
  EXPECT_EQ("--threads: '0' is not a positive integer", parseDatasetArgs({"--threads", "0"}).error);
  EXPECT_EQ("--seed: '-1' is not a non-negative integer", parseDatasetArgs({"--seed", "-1"}).error);
  EXPECT_EQ("unknown option '--episode'", parseDatasetArgs({"--episode", "3"}).error);
}

TEST(ParseDatasetArgs, TrajectoryModes) {
  const auto mode = [](const std::string& name) { return parseDatasetArgs({"--mode", name}).options.config.mode; };
  EXPECT_EQ(TensionMode::kIid, mode("iid"));
  EXPECT_EQ(TensionMode::kIid, mode("uniform"));
  EXPECT_EQ(TensionMode::kPointToPoint, mode("point_to_point"));
  EXPECT_EQ(TensionMode::kReversal, mode("reversal"));
  EXPECT_EQ(TensionMode::kMixture, mode("mixture"));
  EXPECT_EQ("--mode: 'gauss' is not one of iid, walk, point_to_point, reversal, mixture",
            parseDatasetArgs({"--mode", "gauss"}).error);
  EXPECT_EQ("--mode: 'Walk' is not one of iid, walk, point_to_point, reversal, mixture",
            parseDatasetArgs({"--mode", "Walk"}).error);
  const DatasetArgs range = parseDatasetArgs({"--mode", "mixture", "--step-range", "0.2:0.4"});
  ASSERT_EQ("", range.error);
  EXPECT_EQ(0.2, range.options.config.shape.walk_step_min);
  EXPECT_EQ(0.4, range.options.config.shape.walk_step_max);
  for (const char* bad : {"0.4:0.2", "0.2", "0:1", "a:b", "0.2:inf", ":1"}) {
    EXPECT_EQ(std::string("--step-range: '") + bad + "' is not LO:HI newtons with 0 < LO <= HI",
              parseDatasetArgs({"--mode", "walk", "--step-range", bad}).error);
  }
  EXPECT_EQ("the walk steps [0.5, 20] N must be positive, in order and at most the maximum tension (10 N)",
            parseDatasetArgs({"--mode", "walk", "--step-range", "0.5:20"}).error);
  EXPECT_EQ("--step and --step-range apply to --mode walk and mixture only",
            parseDatasetArgs({"--mode", "point_to_point", "--step-range", "0.2:0.4"}).error);
  // The default walk range (up to 1 N) limits --max-tension only where walks are drawn.
  EXPECT_EQ("", parseDatasetArgs({"--max-tension", "0.5"}).error);
  EXPECT_EQ("the walk steps [0.1, 1] N must be positive, in order and at most the maximum tension (0.5 N)",
            parseDatasetArgs({"--mode", "mixture", "--max-tension", "0.5"}).error);
  DatasetConfig config;
  config.shape.ramp_steps_min = 0;
  EXPECT_EQ("the ramp steps [0, 30] must be in order within [1, 100000]", validate(config));
  config = DatasetConfig();
  config.shape.dwell_steps_max = 0;
  EXPECT_EQ("the dwell steps [1, 0] must be in order within [1, 100000]", validate(config));
  config = DatasetConfig();
  config.shape.reversal_peak_min = 1.5;
  EXPECT_EQ("the smallest reversal peak must be in (0, 1] of the maximum tension", validate(config));
}

TEST(FormatProgress, ShowsCountRateAndEta) {
  EXPECT_EQ("250/1000 episodes (25.0 %), 50.0 episodes/s, 10000 steps/s, elapsed 5.0 s, ETA 15 s",
            formatProgress(250, 1000, 200, 5.0));
  EXPECT_EQ("1000/1000 episodes (100.0 %), 50.0 episodes/s, 10000 steps/s, elapsed 20.0 s",
            formatProgress(1000, 1000, 200, 20.0));
}

// ---- HDF5 ----

TEST(DatasetHdf5, RoundTripsIncludingFailedSteps) {
  DatasetConfig config = smallConfig();
  config.episodes = 3;
  config.steps = 4;
  Dataset dataset = generateDataset(config);
  dataset.converged[5] = 0;
  for (int k = 0; k < 3; ++k) dataset.tip_position[3 * 5 + k] = std::nan("");
  const std::string dir = temporaryDirectory();
  const std::string path = dir + "/set.h5";
  writeDatasetHdf5({path, false, {}, false}, dataset, config);
  const Dataset read = readDatasetHdf5(path);
  EXPECT_EQ(3, read.episodes);
  EXPECT_EQ(4, read.steps);
  EXPECT_TRUE(bitwiseEqual(dataset.tensions, read.tensions));
  EXPECT_TRUE(bitwiseEqual(dataset.tip_position, read.tip_position));  // NaN bit patterns too
  EXPECT_TRUE(bitwiseEqual(dataset.converged, read.converged));
  EXPECT_TRUE(bitwiseEqual(dataset.split, read.split));
  EXPECT_EQ(dataset.rest_tip, read.rest_tip);
  EXPECT_EQ(1u, read.failure_count);
  EXPECT_EQ(0, access(path.c_str(), F_OK));
  EXPECT_EQ("set.h5\n", kt_common::runProcess("ls -A '" + dir + "'", "").out);  // no temporary left
  std::remove(path.c_str());
  rmdir(dir.c_str());
}

// /mode per episode (since format 3), read back; a code that names no protocol is refused, a file without /mode too.
TEST(DatasetHdf5, StoresTheModeOfEachEpisode) {
  DatasetConfig config = smallConfig();
  config.mode = TensionMode::kMixture;
  config.episodes = 12;
  config.steps = 3;
  const Dataset dataset = generateDataset(config);
  const std::string dir = temporaryDirectory();
  const std::string path = dir + "/set.h5";
  writeDatasetHdf5({path, false, {}, false}, dataset, config);
  const Dataset read = readDatasetHdf5(path);
  EXPECT_TRUE(bitwiseEqual(dataset.mode, read.mode));
  EXPECT_GT(std::set<std::uint8_t>(read.mode.begin(), read.mode.end()).size(), 2u);
  {
    H5::H5File file(path, H5F_ACC_RDWR);
    H5::DataSet mode = file.openDataSet("mode");
    EXPECT_EQ("1", stringAttribute(mode, "units"));
    EXPECT_EQ("per episode: its tension protocol, 0 iid, 1 walk, 2 point_to_point, 3 reversal",
              stringAttribute(mode, "description"));
    EXPECT_EQ("mixture", stringAttribute(file.openGroup("/"), "mode"));
    const std::uint8_t bad[12] = {0, 1, 2, 3, 4, 0, 0, 0, 0, 0, 0, 0};
    mode.write(bad, H5::PredType::NATIVE_UINT8);
  }
  try {
    readDatasetHdf5(path);
    ADD_FAILURE() << "a mode code 4 was read";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(path + ": /mode holds 4, not one of 0 iid, 1 walk, 2 point_to_point, 3 reversal", e.what());
  }
  H5::H5File(path, H5F_ACC_RDWR).unlink("mode");
  try {
    readDatasetHdf5(path);
    ADD_FAILURE() << "a file without /mode was read";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(path + ": no /mode", std::string(e.what()));
  }
  Dataset bad = dataset;
  bad.mode[3] = 5;
  ASSERT_TRUE(validateValues(bad, 10.0));
  EXPECT_EQ("episode 3: mode 5 is not one of 0 iid, 1 walk, 2 point_to_point, 3 reversal", *validateValues(bad, 10.0));
  kt_common::runProcess("rm -rf '" + dir + "'", "");
}

TEST(DatasetHdf5, ReportsAnUnwritablePath) {
  DatasetConfig config = smallConfig();
  config.episodes = 1;
  config.steps = 1;
  const Dataset dataset = generateDataset(config);
  EXPECT_THROW(writeDatasetHdf5({"/nonexistent-directory/set.h5", false, {}, false}, dataset, config),
               std::runtime_error);
}

// A few hundred bytes can declare an extent of 4e18 values (chunked storage, never written): the reader refuses it
// before allocating, instead of asking for exabytes.
TEST(DatasetHdf5, RefusesADeclaredExtentBeyondWhatKtDatasetWrites) {
  DatasetConfig config = smallConfig();
  config.episodes = 2;
  config.steps = 3;
  const std::string dir = temporaryDirectory();
  const std::string path = dir + "/crafted.h5";
  writeDatasetHdf5({path, false, {}, false}, generateDataset(config), config);
  {
    H5::H5File file(path, H5F_ACC_RDWR);
    file.unlink("tensions");
    const hsize_t dims[3] = {1000000000ULL, 1000000000ULL, 4};
    const hsize_t chunk[3] = {1, 1, 4};
    H5::DSetCreatPropList layout;
    layout.setChunk(3, chunk);
    file.createDataSet("tensions", H5::PredType::IEEE_F64LE, H5::DataSpace(3, dims), layout);
  }
  try {
    readDatasetHdf5(path);
    ADD_FAILURE() << "the crafted file was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string::npos, std::string(e.what()).find("/tensions declares more than")) << e.what();
    EXPECT_NE(std::string::npos, std::string(e.what()).find(path)) << e.what();
  }
  std::remove(path.c_str());
  rmdir(dir.c_str());
}

// Each array as kt_dataset writes it, or refused before anything is allocated: values declared but never stored
// (they read as fill values: a file of a few hundred bytes gave 320 MB of zeros), values behind a filter (a few
// compressed bytes can expand to gigabytes), another type, another shape, a /limb_yaml above its bound.
TEST(DatasetHdf5, RefusesArraysNotStoredAsKtDatasetWritesThem) {
  DatasetConfig config = smallConfig();
  config.episodes = 2;
  config.steps = 3;
  const Dataset dataset = generateDataset(config);
  const std::string dir = temporaryDirectory();
  const std::string path = dir + "/set.h5";
  auto replaced = [&](const char* name, const H5::DataType& type, const H5::DataSpace& space,
                      const H5::DSetCreatPropList& layout) {
    writeDatasetHdf5({path, true, {}, false}, dataset, config);
    H5::H5File file(path, H5F_ACC_RDWR);
    file.unlink(name);
    return file.createDataSet(name, type, space, layout);
  };
  auto error = [&] {
    try {
      readDatasetHdf5(path);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(read)");
  };
  const hsize_t steps[2] = {2, 3}, chunk[2] = {1, 3}, values[3] = {2, 3, 4}, rest[1] = {1000};
  H5::DSetCreatPropList chunked;
  chunked.setChunk(2, chunk);
  replaced("residual", H5::PredType::IEEE_F64LE, H5::DataSpace(2, steps), chunked);
  EXPECT_NE(std::string::npos, error().find(path + ": /residual does not store its 6 values in the file")) << error();

  H5::DSetCreatPropList deflated;
  const hsize_t tension_chunk[3] = {1, 3, 4};
  deflated.setChunk(3, tension_chunk);
  deflated.setDeflate(9);
  replaced("tensions", H5::PredType::IEEE_F64LE, H5::DataSpace(3, values), deflated)
      .write(dataset.tensions.data(), H5::PredType::NATIVE_DOUBLE);
  EXPECT_NE(std::string::npos, error().find(path + ": /tensions does not store its 24 values")) << error();

  replaced("iterations", H5::PredType::IEEE_F64LE, H5::DataSpace(2, steps), H5::DSetCreatPropList::DEFAULT);
  EXPECT_EQ(path + ": /iterations is not of 4-byte integer values", error());

  const std::vector<double> many(1000, 0.5);
  replaced("rest_tip", H5::PredType::IEEE_F64LE, H5::DataSpace(1, rest), H5::DSetCreatPropList::DEFAULT)
      .write(many.data(), H5::PredType::NATIVE_DOUBLE);
  EXPECT_EQ(path + ": /rest_tip has an unexpected shape", error());

  const std::string long_text(kMaxLimbYamlBytes + 1, '#');
  const H5::StrType long_string(H5::PredType::C_S1, long_text.size());
  replaced("limb_yaml", long_string, H5::DataSpace(H5S_SCALAR), H5::DSetCreatPropList::DEFAULT)
      .write(long_text, long_string);
  EXPECT_EQ(path + ": /limb_yaml is not a fixed-length string of at most 65536 bytes", error());

  writeDatasetHdf5({path, true, {}, false}, dataset, config);
  EXPECT_TRUE(bitwiseEqual(dataset.tensions, readDatasetHdf5(path).tensions));
  kt_common::runProcess("rm -rf '" + dir + "'", "");
}

// 30 bytes of a small file set to random values (seeds 0-299) or 30 of its bits flipped (300-399): each damaged file
// is read or refused with an error, never a crash or a hang. The reader of format 3 crashed or hung at seeds 163
// and 289 (in libhdf5's global heap, H5HG_read, reading the variable-length limb_yaml; and a 5 s calloc of a buffer
// the damaged file declared). Each read runs in a child process, so that a crash or a hang (10 s) fails this test
// with its seed instead of ending it.
TEST(DatasetHdf5, DamagedFilesAreAnErrorNeverACrash) {
  DatasetConfig config;
  config.episodes = 3;
  config.steps = 4;
  config.seed = 7;
  const Dataset dataset = generateDataset(config);
  const std::string image = encodeDatasetHdf5(dataset, config);
  const std::string dir = temporaryDirectory();
  const std::string path = dir + "/damaged.h5";
  constexpr int kRead = 10, kRefused = 11;
  int read = 0, refused = 0;
  for (int seed = 0; seed < 400; ++seed) {
    std::mt19937 random(static_cast<std::mt19937::result_type>(seed));
    std::string bytes = image;
    for (int k = 0; k < 30; ++k) {
      const std::size_t at = random() % bytes.size();
      if (seed < 300) {
        bytes[at] = static_cast<char>(random());
      } else {
        bytes[at] = static_cast<char>(bytes[at] ^ (1 << (random() % 8)));
      }
    }
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      alarm(10);
      try {
        readDatasetHdf5(path);
        _exit(kRead);
      } catch (const std::runtime_error&) {
        _exit(kRefused);
      }
    }
    int status = 0;
    ASSERT_EQ(pid, waitpid(pid, &status, 0));
    ASSERT_TRUE(WIFEXITED(status)) << "seed " << seed << ": signal " << WTERMSIG(status);
    // Any other status is a sanitizer's report (exit code 1) or an exception that escaped.
    ASSERT_TRUE(WEXITSTATUS(status) == kRead || WEXITSTATUS(status) == kRefused)
        << "seed " << seed << ": exit status " << WEXITSTATUS(status);
    ++(WEXITSTATUS(status) == kRead ? read : refused);
  }
  EXPECT_GT(refused, 350);
  EXPECT_GT(read, 0);  // e.g. a changed tension value
  std::ofstream(path, std::ios::binary | std::ios::trunc) << image;
  EXPECT_TRUE(bitwiseEqual(dataset.tip_position, readDatasetHdf5(path).tip_position));
  kt_common::runProcess("rm -rf '" + dir + "'", "");
}

TEST(DatasetValues, RejectsImplausibleTensionsAndTips) {
  DatasetConfig config = smallConfig();
  config.episodes = 2;
  config.steps = 3;
  Dataset dataset = generateDataset(config);
  EXPECT_FALSE(validateValues(dataset, 10.0));
  Dataset huge = dataset;
  huge.tensions[4 * 4 + 1] = 1e300;
  const auto problem = validateValues(huge, 10.0);
  ASSERT_TRUE(problem);
  EXPECT_EQ("episode 1 step 1: tension of tendon 2 is 1e+300 N, above the maximum of 10 N", *problem);
  Dataset nan_tip = dataset;
  nan_tip.tip_position[3] = std::nan("");
  ASSERT_TRUE(validateValues(nan_tip, 10.0));
  EXPECT_NE(std::string::npos, validateValues(nan_tip, 10.0)->find("tip of a converged step is not finite"));
  nan_tip.converged[1] = 0;  // a failed step's NaN tip is how failures are recorded
  EXPECT_FALSE(validateValues(nan_tip, 10.0));
}

TEST(ParseDatasetArgs, BoundsEveryNumber) {
  const auto error = [](std::vector<std::string> args) { return parseDatasetArgs(args).error; };
  EXPECT_EQ("the walk steps [1e+308, 1e+308] N must be positive, in order and at most the maximum tension (10 N)",
            error({"--mode", "walk", "--step", "1e308"}));
  EXPECT_EQ("--step: 'inf' is not a positive number of newtons", error({"--mode", "walk", "--step", "inf"}));
  EXPECT_EQ("--fluid-density 1e+308 must be in [0, 25000] kg/m^3", error({"--fluid-density", "1e308"}));
  EXPECT_EQ("--gravity 1000 must be in [0, 100] m/s^2 (0 disables gravity)", error({"--gravity", "1000"}));
  EXPECT_EQ("--max-tension 1e+300 must be in (0, 1000] N", error({"--max-tension", "1e300"}));
  EXPECT_EQ("--nodes: '2147483647' is not an integer in [2, 10000]", error({"--nodes", "2147483647"}));
  EXPECT_EQ("episodes x steps = 100000 x 1000 is above the limit of 10000000 steps",
            error({"--episodes", "100000", "--steps", "1000"}));
  EXPECT_EQ("--episodes: '99999999999' is not a positive integer", error({"--episodes", "99999999999"}));
  EXPECT_EQ("threads must be in [1, 256]", error({"--threads", "1000"}));
  EXPECT_EQ("", error({"--mode", "walk", "--step", "10", "--fluid-density", "25000", "--gravity", "100"}));
}

TEST(KtDatasetBinary, SmallRunGivesAReadableFileWithTheDocumentedLayout) {
  const std::string dir = temporaryDirectory();
  const std::string path = dir + "/small.h5";
  const std::string command = std::string("'") + KT_DATASET_BINARY + "' --episodes 5 --threads 2 --seed 7 --out '" +
                              path + "' > '" + dir + "/out' 2> '" + dir + "/err'";
  const int raw = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  const std::string out = readFile(dir + "/out");
  const std::string err = readFile(dir + "/err");
  ASSERT_EQ(0, WEXITSTATUS(raw)) << err;
  EXPECT_NE(std::string::npos, out.find("Table I")) << out;
  EXPECT_NE(std::string::npos, out.find("train split: 4 of 5 episodes")) << out;
  EXPECT_NE(std::string::npos, out.find("| Mean   |")) << out;
  EXPECT_NE(std::string::npos, err.find("5/5 episodes")) << err;  // the final progress report

  const Dataset dataset = readDatasetHdf5(path);
  EXPECT_EQ(5, dataset.episodes);
  EXPECT_EQ(200, dataset.steps);
  EXPECT_EQ(5u * 200u * 4u, dataset.tensions.size());
  EXPECT_EQ(5u * 200u * 3u, dataset.tip_position.size());
  EXPECT_EQ(1, std::accumulate(dataset.split.begin(), dataset.split.end(), 0));
  for (int e = 0; e < 5; ++e) {
    EXPECT_EQ(Tensions::Zero(), dataset.tension(e, 0));
    EXPECT_LT((dataset.tip(e, 0) - Eigen::Vector3d(0.6, 0, 0)).norm(), 1e-12);
  }
  EXPECT_GE(*std::min_element(dataset.tensions.begin(), dataset.tensions.end()), 0.0);
  EXPECT_LE(*std::max_element(dataset.tensions.begin(), dataset.tensions.end()), 10.0);
  for (std::uint8_t c : dataset.converged) EXPECT_EQ(1, c);

  // The same file through the plain HDF5 API, as an h5py user sees it.
  H5::H5File file(path, H5F_ACC_RDONLY);
  H5::DataSet tips = file.openDataSet("tip_position");
  EXPECT_EQ(H5T_FLOAT, tips.getTypeClass());
  EXPECT_EQ(8u, tips.getDataType().getSize());
  EXPECT_EQ("m", stringAttribute(tips, "units"));
  EXPECT_EQ("N", stringAttribute(file.openDataSet("tensions"), "units"));
  EXPECT_EQ(1u, file.openDataSet("converged").getDataType().getSize());
  const H5::Group root = file.openGroup("/");
  EXPECT_EQ("iid", stringAttribute(root, "mode"));
  EXPECT_EQ("0 iid, 1 walk, 2 point_to_point, 3 reversal", stringAttribute(root, "mode_codes"));
  EXPECT_EQ(std::vector<std::uint8_t>(5, 0), dataset.mode);
  EXPECT_EQ("inextensible", stringAttribute(root, "axial_law"));
  unsigned long long seed = 0;
  root.openAttribute("seed").read(H5::PredType::NATIVE_ULLONG, &seed);
  EXPECT_EQ(7u, seed);
  double gravity = 0.0;
  root.openAttribute("gravity").read(H5::PredType::NATIVE_DOUBLE, &gravity);
  EXPECT_DOUBLE_EQ(9.81, gravity);
  double friction = -1.0;
  root.openAttribute("tendon_friction").read(H5::PredType::NATIVE_DOUBLE, &friction);
  EXPECT_EQ(0.0, friction);
  int steps = 0;
  root.openAttribute("steps").read(H5::PredType::NATIVE_INT, &steps);
  EXPECT_EQ(200, steps);
  long long version = 0;
  root.openAttribute("format_version").read(H5::PredType::NATIVE_LLONG, &version);
  EXPECT_EQ(kDatasetFormatVersion, version);
  H5::DataSet limb = file.openDataSet("limb_yaml");
  std::string limb_text;
  limb.read(limb_text, limb.getStrType());
  EXPECT_EQ(toLimbYaml(LimbFile{}), limb_text);  // the defaults, as the run used them
  EXPECT_EQ("text", stringAttribute(limb, "units"));
  EXPECT_FALSE(root.attrExists("limb_yaml"));
  EXPECT_FALSE(root.attrExists("rest_tip"));
  file.close();
  EXPECT_EQ(toLimbYaml(LimbFile{}), dataset.limb_yaml);

  for (const char* name : {"/small.h5", "/out", "/err"}) std::remove((dir + name).c_str());
  rmdir(dir.c_str());
}

// ---- the output file (kt_dataset must not replace /dev/full, overwrite datasets or crash on a failed write) ----

namespace {

struct DatasetBinaryRun {
  kt_common::ProcessResult run;
  std::string command;
};

DatasetBinaryRun runDataset(const std::string& flags, const std::string& prefix = "") {
  const std::string command = prefix + "'" + KT_DATASET_BINARY + "' --episodes 3 --steps 4 --quiet " + flags;
  return {kt_common::runProcess(command, ""), command};
}

}  // namespace

TEST(KtDatasetBinary, RefusesAnExistingFileWithoutForceAndReplacesItWithForce) {
  const std::string dir = temporaryDirectory();
  const std::string path = dir + "/set.h5";
  ASSERT_EQ(0, runDataset("--seed 1 --out '" + path + "'").run.status);
  const std::string first = readFile(path);
  const auto again = runDataset("--seed 2 --out '" + path + "'");
  EXPECT_EQ(1, again.run.status);
  EXPECT_NE(std::string::npos, again.run.err.find("exists (use --force to replace it)")) << again.run.err;
  EXPECT_EQ(std::string::npos, again.run.out.find("Table I")) << "refused before the generation";
  EXPECT_EQ(first, readFile(path));
  const auto forced = runDataset("--seed 2 --force --out '" + path + "'");
  EXPECT_EQ(0, forced.run.status) << forced.run.err;
  EXPECT_NE(first, readFile(path));
  EXPECT_EQ(3, readDatasetHdf5(path).episodes);
  kt_common::runProcess("rm -rf '" + dir + "'", "");
}

TEST(KtDatasetBinary, RefusesDevicesFifosAndFoldersEvenWithForce) {
  const std::string dir = temporaryDirectory();
  const std::string device = kt_common::characterDeviceIn(dir);
  ASSERT_EQ(0, mkfifo((dir + "/fifo").c_str(), 0644));
  for (const std::string& target : {device, std::string("/dev/null"), dir + "/fifo", dir}) {
    const auto refused = runDataset("--force --out '" + target + "'");
    EXPECT_EQ(1, refused.run.status) << target;
    EXPECT_NE(std::string::npos, refused.run.err.find("not a regular file; refusing to replace it"))
        << target << ": " << refused.run.err;
  }
  EXPECT_TRUE(kt_common::isCharacterDevice(device));
  EXPECT_TRUE(kt_common::isCharacterDevice("/dev/null"));
  struct stat fifo {};
  ASSERT_EQ(0, lstat((dir + "/fifo").c_str(), &fifo));
  EXPECT_TRUE(S_ISFIFO(fifo.st_mode));
  EXPECT_EQ(0, runDataset("--out '" + dir + "/good.h5'").run.status);  // a good target still works
  kt_common::runProcess("rm -rf '" + dir + "'", "");
}

TEST(KtDatasetBinary, AFailedWriteIsAnErrorWithTheOldFileIntactAndNoTemporary) {
  const std::string dir = temporaryDirectory();
  const std::string path = dir + "/set.h5";
  ASSERT_EQ(0, runDataset("--out '" + path + "'").run.status);
  const std::string before = readFile(path);
  // `ulimit -f 8`: 4 KiB (sh counts 512-byte blocks), far below the file; SIGXFSZ left at its default (kill), so
  // the tool must handle it itself. Formerly "H5Dwrite failed", then SIGSEGV in libhdf5's close.
  const std::string limited = "ulimit -f 8; exec ";
  const auto failed = runDataset("--episodes 20 --steps 50 --force --out '" + path + "'", limited);
  EXPECT_EQ(1, failed.run.status) << failed.run.err;
  EXPECT_NE(std::string::npos, failed.run.err.find("cannot write " + path + ": File too large")) << failed.run.err;
  EXPECT_EQ(before, readFile(path));
  EXPECT_EQ("set.h5\n", kt_common::runProcess("ls -A '" + dir + "'", "").out);
  EXPECT_EQ(0, runDataset("--force --out '" + path + "'").run.status);
  kt_common::runProcess("rm -rf '" + dir + "'", "");
}

TEST(KtDatasetBinary, BadNumbersAreUsageErrorsAndCreateNothing) {
  const std::string dir = temporaryDirectory();
  const std::string out = "--out '" + dir + "/x.h5' ";
  for (const char* flags :
       {"--mode walk --step 1e308", "--fluid-density 1e308", "--gravity 1e308", "--nodes 2147483647",
        "--episodes 100000 --steps 1000", "--mode gauss", "--mode reversal --step 0.5"}) {
    const auto refused = runDataset(out + flags);
    EXPECT_EQ(1, refused.run.status) << flags;
    EXPECT_NE(std::string::npos, refused.run.err.find("Try ")) << flags << ": " << refused.run.err;
  }
  EXPECT_EQ("", kt_common::runProcess("ls -A '" + dir + "'", "").out);
  const auto coarse = runDataset(out + "--nodes 5");
  EXPECT_EQ(0, coarse.run.status) << coarse.run.err;
  EXPECT_NE(std::string::npos, coarse.run.err.find("warning: --nodes 5 is below 22")) << coarse.run.err;
  kt_common::runProcess("rm -rf '" + dir + "'", "");
}

// ---- the limb of the data (format version 2) ----

TEST(KtDatasetBinary, StoresTheLimbFileOfTheRunAndReadsItBack) {
  const std::string dir = temporaryDirectory();
  const std::string limb_path = dir + "/stiff.yaml";
  std::ofstream(limb_path) << "material:\n  youngs_modulus: 87500.0\ngeometry:\n  tendon_offset_tip: 0.003575\n";
  const std::string path = dir + "/stiff.h5";
  const DatasetBinaryRun run = runDataset("--limb '" + limb_path + "' --gravity 9.0 --out '" + path + "'");
  ASSERT_EQ(0, run.run.status) << run.command << "\n" << run.run.err;
  const Dataset dataset = readDatasetHdf5(path);
  const LimbFile stored = parseLimbYaml(dataset.limb_yaml, "limb_yaml");
  LimbFile expected = readLimbFile(limb_path);
  expected.model.environment.gravity = 9.0;  // the flag over the file
  EXPECT_EQ(toLimbYaml(expected), toLimbYaml(stored));
  EXPECT_EQ(87500.0, stored.model.material.youngs_modulus);
  // The data are the stiffer limb's: its rest-to-loaded tips differ from the default limb's.
  DatasetConfig config;
  config.episodes = 3;
  config.steps = 4;
  config.seed = 1;
  config.threads = 1;
  const Dataset defaults = generateDataset(config);
  config.model.limb = expected;
  const Dataset stiff = generateDataset(config);
  EXPECT_TRUE(bitwiseEqual(stiff.tip_position, dataset.tip_position));
  EXPECT_FALSE(bitwiseEqual(defaults.tip_position, dataset.tip_position));

  const DatasetBinaryRun bad = runDataset("--limb '" + dir + "' --out '" + dir + "/bad.h5'");
  EXPECT_EQ(1, bad.run.status);
  EXPECT_NE(std::string::npos, bad.run.err.find(dir + ": is a directory")) << bad.run.err;
  EXPECT_NE(0, access((dir + "/bad.h5").c_str(), F_OK));
  kt_common::runProcess("rm -rf '" + dir + "'", "");
}

// A file of format 3 or older (its limb a root attribute, no /limb_yaml) is refused as one; a /limb_yaml that is not
// a limb file is refused with the file named.
TEST(DatasetHdf5, AnOlderFormatAndABrokenLimbAreRefused) {
  DatasetConfig config = smallConfig();
  config.episodes = 2;
  config.steps = 3;
  const Dataset dataset = generateDataset(config);
  const std::string dir = temporaryDirectory();
  const std::string path = dir + "/set.h5";
  writeDatasetHdf5({path, false, {}, false}, dataset, config);
  auto error = [&] {
    try {
      readDatasetHdf5(path);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(read)");
  };
  {
    H5::H5File file(path, H5F_ACC_RDWR);
    file.unlink("limb_yaml");
    H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
    file.openGroup("/").createAttribute("limb_yaml", type, H5::DataSpace(H5S_SCALAR)).write(type, toLimbYaml({}));
  }
  EXPECT_EQ(path +
                ": no /limb_yaml: a dataset of format 3 or older, whose limb is an attribute, which this reader "
                "does not read (write it again with kt_dataset)",
            error());
  {
    H5::H5File file(path, H5F_ACC_RDWR);
    const std::string broken = "material: [1";
    H5::StrType type(H5::PredType::C_S1, broken.size());
    file.createDataSet("limb_yaml", type, H5::DataSpace(H5S_SCALAR)).write(broken, type);
  }
  EXPECT_NE(std::string::npos, error().find(path + ": /limb_yaml: malformed YAML")) << error();
  kt_common::runProcess("rm -rf '" + dir + "'", "");
}
