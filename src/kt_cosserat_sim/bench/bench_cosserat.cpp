// Google Benchmark of the forward model at the default node count, and of dataset generation.
//   devel/lib/kt_cosserat_sim/bench_cosserat [--benchmark_filter=REGEX] [--benchmark_repetitions=N]
// Solve benchmarks report the time per solve (one iteration = one solve):
//   BM_TwoStage_NoGravity          random uniform tensions in [0, 10] N, no gravity (a single pass, no iteration)
//   BM_TwoStage_GravityCold        random uniform tensions, fresh water, resetWarmStart() before every solve
//   BM_TwoStage_GravityWarmRandom  random uniform tensions, warm start from the previous (unrelated) configuration,
//                                  i.e. what the paper's dataset protocol costs per step
//   BM_TwoStage_GravityWarmWalk    fresh water, warm start along a smooth walk (0.1 N increments, reflected)
//   BM_Shooting_NoGravityCold      the shooting solver (verification path), for reference: random uniform tensions,
//                                  no gravity, resetWarmStart() before every solve (its warm start from an unrelated
//                                  configuration often fails to converge)
//   BM_Shooting_GravityWarmWalk    the shooting solver along the smooth walk, fresh water
// BM_Dataset/threads:T generates 4 episodes x 200 steps (the paper's protocol, gravity on) per iteration on T
// threads and reports real time; items_per_second = solved steps per second.
#include "kt_cosserat_sim/dataset.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"

#include <benchmark/benchmark.h>

#include <vector>

namespace {

using namespace kt_cosserat_sim;

LimbModel model(bool gravity) {
  LimbModel m;
  if (!gravity) m.environment.gravity = 0.0;
  return m;
}

std::vector<Tensions> uniformTensions(std::size_t count) {
  cli::EpisodeRandom random(12345, 0);
  std::vector<Tensions> tensions(count);
  for (Tensions& T : tensions) {
    for (int i = 0; i < kTendonCount; ++i) T(i) = 10.0 * random.uniform();
  }
  return tensions;
}

std::vector<Tensions> walkTensions(std::size_t count, double step) {
  cli::EpisodeRandom random(54321, 0);
  std::vector<Tensions> tensions(count, Tensions::Zero());
  for (std::size_t k = 1; k < count; ++k) {
    for (int i = 0; i < kTendonCount; ++i) {
      tensions[k](i) = cli::reflectInto(tensions[k - 1](i) + step * random.gaussian(), 10.0);
    }
  }
  return tensions;
}

void runSolves(benchmark::State& state, SolverKind kind, bool gravity, bool cold, const std::vector<Tensions>& inputs) {
  auto solver = makeForwardSolver(model(gravity), SolverOptions{}, kind);
  std::size_t k = 0;
  long failures = 0;
  long iterations = 0;
  for (auto _ : state) {
    if (cold) solver->resetWarmStart();
    const RodSolution solution = solver->solve(inputs[k]);
    benchmark::DoNotOptimize(solution.p.data());
    failures += solution.converged ? 0 : 1;
    iterations += solution.iterations;
    if (++k == inputs.size()) k = 0;
  }
  state.counters["not_converged"] = static_cast<double>(failures);
  state.counters["iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
}

const std::vector<Tensions>& uniform() {
  static const std::vector<Tensions> inputs = uniformTensions(4096);
  return inputs;
}
const std::vector<Tensions>& walk() {
  static const std::vector<Tensions> inputs = walkTensions(4096, 0.1);
  return inputs;
}

void BM_TwoStage_NoGravity(benchmark::State& state) {
  runSolves(state, SolverKind::kTwoStage, false, false, uniform());
}
void BM_TwoStage_GravityCold(benchmark::State& state) {
  runSolves(state, SolverKind::kTwoStage, true, true, uniform());
}
void BM_TwoStage_GravityWarmRandom(benchmark::State& state) {
  runSolves(state, SolverKind::kTwoStage, true, false, uniform());
}
void BM_TwoStage_GravityWarmWalk(benchmark::State& state) {
  runSolves(state, SolverKind::kTwoStage, true, false, walk());
}
void BM_Shooting_NoGravityCold(benchmark::State& state) {
  runSolves(state, SolverKind::kShooting, false, true, uniform());
}
void BM_Shooting_GravityWarmWalk(benchmark::State& state) {
  runSolves(state, SolverKind::kShooting, true, false, walk());
}

BENCHMARK(BM_TwoStage_NoGravity)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TwoStage_GravityCold)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TwoStage_GravityWarmRandom)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TwoStage_GravityWarmWalk)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Shooting_NoGravityCold)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Shooting_GravityWarmWalk)->Unit(benchmark::kMicrosecond);

void BM_Dataset(benchmark::State& state) {
  cli::DatasetConfig config;
  config.episodes = 4;
  config.threads = static_cast<int>(state.range(0));
  std::uint64_t seed = 1;
  for (auto _ : state) {
    config.seed = seed++;
    const cli::Dataset dataset = cli::generateDataset(config);
    benchmark::DoNotOptimize(dataset.tip_position.data());
  }
  const double steps = static_cast<double>(config.episodes) * config.steps;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * steps));
  state.counters["episodes_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations() * config.episodes), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Dataset)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
