// kt_inverse_bench (Google Benchmark): the Eigen runtime at batch 1 on one thread, random weights at the paper's
// configuration (12 layers, d = 128, 8 heads, 25-token window; FFNN 3 -> 256 -> 256 -> 4).
//   BM_KtWindowStep: the paper model, window full, one new waypoint (slide + full 25-token recompute)
//   BM_KtStreamStep: KT-stream, 25-token rolling cache full, one new waypoint (one incremental step)
//   BM_FfnnPredict:  the FFNN baseline, one prediction
// Targets: <= 1000 us, <= 150 us, <= 5 us.
#include <benchmark/benchmark.h>

#include <cmath>

#include "kt_inverse/ffnn_runtime.hpp"
#include "kt_inverse/gpt_runtime.hpp"
#include "kt_inverse/random_weights.hpp"

using namespace kt_inverse;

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

}  // namespace

BENCHMARK(BM_KtWindowStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KtStreamStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FfnnPredict)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
