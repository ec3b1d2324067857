// kt_inverse_bench (Google Benchmark): the Eigen runtime at batch 1 on one thread, random weights at the paper's
// configuration (12 layers, d = 128, 8 heads, 25-token window; FFNN 3 -> 256 -> 256 -> 4).
//   BM_KtWindowStep: the paper model, window full, one new waypoint (slide + full 25-token recompute)
//   BM_KtStreamStep: KT-stream, 25-token rolling cache full, one new waypoint (one incremental step)
//   BM_FfnnPredict:  the FFNN baseline, one prediction
//   BM_RefineGoal:   TipRefiner (exact IK) on one goal, the default limb in water, warm-started from the shipped
//                    KT-stream model's prediction in closed loop, on goals as the test split has them (tips of
//                    uniform random tensions); counters median_us, p99_us (per goal), solves (mean per goal)
//   BM_ManeuverGoal/K/S/L/X: ManeuverPlanner (approach maneuvers) at tendon friction 0.2 on goals made by another
//                    history, from rest, each answer's commands applied in order by a simulator carrying the friction
//                    state; K = 0: a 300-step walk of all four tensions (N(0, 0.4 N) steps clipped to [0, 10] N), 1:
//                    100 random jumps (uniform tensions applied in sequence), 2: 100 tips of uniform tensions pulled
//                    from rest; the guess is the previous command; S = 0: the single command after the solved
//                    maneuvers' starts (kt_ik's order), 1: before them (ManeuverOptions' default); L = 1: the search
//                    at ManeuverOptions' search_tolerance (the default), 0: at the limb's tolerance; X = 1: the
//                    planner starts from the shipped maneuver experience of the limb (learnShippedExperience,
//                    models/maneuvers_mu02.csv, made from other seeds' goals), 0: without solved maneuvers. Counters:
//                    within_50um and unreachable (shares of goals), err_mean_mm, err_p95_mm, err_max_mm (on the
//                    simulator), median_us, p99_us, mean_us, solves and commands (mean per goal)
// Targets: <= 1000 us, <= 150 us, <= 5 us; refinement <= 1000 us median, <= 3000 us p99; maneuvers <= 2000 us median,
// <= 20000 us p99.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "kt_common/quantile.hpp"
#include "kt_inverse/default_model.hpp"
#include "kt_inverse/ffnn_runtime.hpp"
#include "kt_inverse/gpt_runtime.hpp"
#include "kt_inverse/maneuver_planner.hpp"
#include "kt_inverse/random_weights.hpp"
#include "kt_inverse/tension_predictor.hpp"
#include "kt_inverse/tip_refiner.hpp"

using namespace kt_inverse;
using kt_common::quantile;

namespace {

// Waypoints along a small circle, as a sequence of commands would be.
struct Waypoints {
  int n = 0;
  void next(Eigen::Vector3d& r, Eigen::Vector4d& T, Eigen::Vector3d& rd) {
    const double a = 0.05 * n++;
    r << 0.45, 0.1 * std::cos(a), 0.1 * std::sin(a);
    T << 2 + std::cos(a), 2 + std::sin(a), 2 - std::cos(a), 2 - std::sin(a);
    rd = r + Eigen::Vector3d(0.0, 0.002, 0.002);
  }
};

void runGpt(benchmark::State& state, ModelKind kind) {
  GptRuntime rt(randomWeights(kind, GptConfig{}, FfnnConfig{}, 1), "bench");
  Waypoints w;
  Eigen::Vector3d r, rd;
  Eigen::Vector4d T;
  for (int i = 0; i < 2 * rt.config().block_size; ++i) {  // window / cache full
    w.next(r, T, rd);
    rt.step(r, T, rd);
  }
  for (auto _ : state) {
    w.next(r, T, rd);
    Eigen::Vector4d y = rt.step(r, T, rd);
    benchmark::DoNotOptimize(y);
  }
}

void BM_KtWindowStep(benchmark::State& state) { runGpt(state, ModelKind::kGptWindow); }
void BM_KtStreamStep(benchmark::State& state) { runGpt(state, ModelKind::kGptStream); }

void BM_FfnnPredict(benchmark::State& state) {
  FfnnRuntime rt(randomWeights(ModelKind::kFfnn, GptConfig{}, FfnnConfig{}, 1), "bench");
  Waypoints w;
  Eigen::Vector3d r, rd;
  Eigen::Vector4d T;
  for (auto _ : state) {
    w.next(r, T, rd);
    Eigen::Vector4d y = rt.predict(rd);
    benchmark::DoNotOptimize(y);
  }
}

void BM_RefineGoal(benchmark::State& state) {
  const kt_cosserat_sim::LimbModel model;  // water, gravity on: the defaults
  const kt_cosserat_sim::SolverOptions options;
  auto predictor = loadPredictor(shippedModelPath(ModelKind::kGptStream), ModelKind::kGptStream);
  // Goals as in the test split: episodes of kEpisodeSteps tips of tensions drawn uniformly in the box.
  constexpr int kEpisodeSteps = 200;
  auto forward = kt_cosserat_sim::makeForwardSolver(model, options);
  const Eigen::Vector3d rest = forward->solve(kt_cosserat_sim::Tensions::Zero()).tipPosition();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> tension(0.0, model.max_tension);
  std::vector<Eigen::Vector3d> goals;
  for (int k = 0; k < 2 * kEpisodeSteps; ++k)
    goals.push_back(forward->solve(kt_cosserat_sim::Tensions(tension(rng), tension(rng), tension(rng), tension(rng)))
                        .tipPosition());

  TipRefiner refiner(model, options, RefinerOptions{});
  Eigen::Vector3d r = rest;
  Eigen::Vector4d T = Eigen::Vector4d::Zero();
  std::vector<double> us;
  double solves = 0.0;
  std::size_t k = 0;
  for (auto _ : state) {
    state.PauseTiming();
    if (k % kEpisodeSteps == 0) {  // a new episode from the rest state
      predictor->reset();
      r = rest;
      T.setZero();
    }
    const Eigen::Vector3d& goal = goals[k++ % goals.size()];
    const Eigen::Vector4d guess = clampTensions(predictor->predict(r, T, goal), model.max_tension);
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    const RefineResult result = refiner.refine(goal, guess, T);
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(result.tensions);
    solves += result.solves;
    r = result.tip;
    T = result.tensions;
  }
  state.counters["median_us"] = quantile(us, 0.5);
  state.counters["p99_us"] = quantile(us, 0.99);
  state.counters["solves"] = solves / static_cast<double>(us.size());
}

void BM_ManeuverGoal(benchmark::State& state) {
  kt_cosserat_sim::LimbModel model;  // water, gravity on: the defaults
  model.tendon_friction = 0.2;
  const kt_cosserat_sim::SolverOptions options;
  const int kind = static_cast<int>(state.range(0));
  const int count = kind == 0 ? 300 : 100;
  // The goals: tips of another history's tensions, by a solver of their own carrying the friction state.
  std::mt19937 rng(17 + kind);
  std::normal_distribution<double> walk_step(0.0, 0.4);
  std::uniform_real_distribution<double> uniform(0.0, model.max_tension);
  auto history = kt_cosserat_sim::makeForwardSolver(model, options);
  std::vector<Eigen::Vector3d> goals;
  Eigen::Vector4d T = Eigen::Vector4d::Zero();
  for (int k = 0; k < count; ++k) {
    for (int i = 0; i < 4; ++i)
      T(i) = kind == 0 ? std::clamp(T(i) + walk_step(rng), 0.0, model.max_tension) : uniform(rng);
    if (kind == 2) history->setFrictionState(kt_cosserat_sim::FrictionState{});
    goals.push_back(history->solve(T).tipPosition());
  }

  ManeuverOptions order;  // second argument 0: kt_ik's order, the single command after the solved maneuvers' starts
  order.single_first = state.range(1) != 0;
  if (state.range(2) == 0) order.search_tolerance = 0.0;  // third argument 0: every solve at the limb's tolerance
  ManeuverPlanner planner(model, options, RefinerOptions{}, order);
  if (state.range(3) != 0) {
    const LearnedExperience shipped = learnShippedExperience(planner, model);
    if (shipped.maneuvers.empty()) {
      state.SkipWithError(shipped.note.c_str());
      return;
    }
  }
  auto limb = kt_cosserat_sim::makeForwardSolver(model, options);  // applies the answers, from rest
  Eigen::Vector4d previous = Eigen::Vector4d::Zero();
  std::vector<double> us, errors;
  double solves = 0.0, commands = 0.0, unreachable = 0.0;
  std::size_t k = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& goal = goals[k++ % goals.size()];
    const auto t0 = std::chrono::steady_clock::now();
    const RefineResult result = planner.plan(goal, previous, previous, limb->frictionState());
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    state.PauseTiming();
    for (const Eigen::Vector4d& command : result.approach) limb->solve(command);
    const kt_cosserat_sim::RodSolution rod = limb->solve(result.tensions);
    errors.push_back(1e3 * (rod.tipPosition() - goal).norm());
    solves += result.solves;
    commands += result.commands();
    unreachable += result.reachable ? 0.0 : 1.0;
    previous = result.tensions;
    state.ResumeTiming();
  }
  const double n = static_cast<double>(us.size());
  state.counters["within_50um"] =
      static_cast<double>(std::count_if(errors.begin(), errors.end(), [](double e) { return e <= 0.05; })) / n;
  state.counters["unreachable"] = unreachable / n;
  state.counters["err_mean_mm"] = std::accumulate(errors.begin(), errors.end(), 0.0) / n;
  state.counters["err_p95_mm"] = quantile(errors, 0.95);
  state.counters["err_max_mm"] = *std::max_element(errors.begin(), errors.end());
  state.counters["median_us"] = quantile(us, 0.5);
  state.counters["p99_us"] = quantile(us, 0.99);
  state.counters["mean_us"] = std::accumulate(us.begin(), us.end(), 0.0) / n;
  state.counters["solves"] = solves / n;
  state.counters["commands"] = commands / n;
}

}  // namespace

BENCHMARK(BM_ManeuverGoal)
    ->Unit(benchmark::kMicrosecond)
    ->Args({0, 0, 1, 1})
    ->Args({0, 0, 1, 0})
    ->Args({0, 1, 1, 1})
    ->Args({0, 1, 1, 0})
    ->Args({0, 0, 0, 0})
    ->Iterations(300);
BENCHMARK(BM_ManeuverGoal)
    ->Unit(benchmark::kMicrosecond)
    ->Args({1, 0, 1, 1})
    ->Args({2, 0, 1, 1})
    ->Args({1, 0, 1, 0})
    ->Args({2, 0, 1, 0})
    ->Args({1, 1, 1, 1})
    ->Args({2, 1, 1, 1})
    ->Args({1, 1, 1, 0})
    ->Args({2, 1, 1, 0})
    ->Args({1, 0, 0, 0})
    ->Args({2, 0, 0, 0})
    ->Iterations(100);
BENCHMARK(BM_RefineGoal)->Unit(benchmark::kMicrosecond)->Iterations(1000);
BENCHMARK(BM_KtWindowStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KtStreamStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FfnnPredict)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
