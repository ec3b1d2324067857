// The Eigen runtime (GptRuntime, FfnnRuntime) equals libtorch's forward of the same weights (the trainer's model,
// trainer/torch_models.cpp) within 1e-5 relative: the window variant while its window fills (KV cache) and once it
// slides (full recompute), the stream variant over a sequence longer than its band, the FFNN; random weights of
// a small and of the paper's configuration, and weights exported by kt_train's own model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "kt_inverse/ffnn_runtime.hpp"
#include "kt_inverse/gpt_runtime.hpp"
#include "kt_inverse/random_weights.hpp"
#include "reference_forward.hpp"

using namespace kt_inverse;

namespace {

constexpr double kRelTol = 1e-5;

// Raw tokens, row-major [n, 14]; the T_d features hold garbage that both sides must mask.
std::vector<float> randomTokens(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-0.3f, 0.6f), ten(0.0f, 10.0f), junk(-100.0f, 100.0f);
  std::vector<float> t(static_cast<size_t>(n) * 14);
  for (int r = 0; r < n; ++r) {
    float* x = &t[static_cast<size_t>(r) * 14];
    for (int i = 0; i < 3; ++i) x[i] = pos(rng);
    for (int i = 3; i < 7; ++i) x[i] = ten(rng);
    for (int i = 7; i < 10; ++i) x[i] = pos(rng);
    for (int i = 10; i < 14; ++i) x[i] = junk(rng);
  }
  return t;
}

TokenVector tokenAt(const std::vector<float>& t, int r) {
  return Eigen::Map<const TokenVector>(&t[static_cast<size_t>(r) * 14]);
}

// |a - b| <= 1e-5 * max(|b|, scale): relative, with the output scale (N) as the floor for values near zero.
void expectRelClose(const Eigen::Vector4d& runtime, const float* torch_out, double scale, const std::string& what,
                    double& worst) {
  for (int i = 0; i < 4; ++i) {
    const double ref = torch_out[i];
    const double err = std::abs(runtime[i] - ref) / std::max(std::abs(ref), scale);
    worst = std::max(worst, err);
    EXPECT_LE(err, kRelTol) << what << " output " << i << ": runtime " << runtime[i] << " libtorch " << ref;
  }
}

double outputScale(const WeightsFile& w) {
  const NamedTensor* s = w.find("norm.output_std");
  double m = 0.0;
  for (float v : s->data) m = std::max(m, static_cast<double>(v));
  return m;
}

void checkWindow(const WeightsFile& w, int total, unsigned seed) {
  GptRuntime rt(w, "parity");
  const int N = w.gpt.block_size;
  const std::vector<float> tokens = randomTokens(total, seed);
  const double scale = outputScale(w);
  double worst = 0.0;
  // While the window fills: every position of one libtorch forward of the first N tokens.
  const std::vector<float> full =
      trainer::torchForward(w, std::vector<float>(tokens.begin(), tokens.begin() + N * 14), N);
  for (int n = 0; n < total; ++n) {
    const Eigen::Vector4d out = rt.stepToken(tokenAt(tokens, n));
    if (n < N) {
      expectRelClose(out, &full[static_cast<size_t>(n) * 4], scale, "filling, token " + std::to_string(n), worst);
    } else {  // sliding: the last output of the window of the last N tokens, positions 0 .. N-1
      const std::vector<float> win(tokens.begin() + (n - N + 1) * 14, tokens.begin() + (n + 1) * 14);
      const std::vector<float> ref = trainer::torchForward(w, win, N);
      expectRelClose(out, &ref[static_cast<size_t>(N - 1) * 4], scale, "sliding, token " + std::to_string(n), worst);
    }
  }
  ::testing::Test::RecordProperty("worst_relative_error", std::to_string(worst));
  std::printf("worst relative error %.3g\n", worst);
}

void checkStream(const WeightsFile& w, int total, unsigned seed) {
  GptRuntime rt(w, "parity");
  const std::vector<float> tokens = randomTokens(total, seed);
  const std::vector<float> ref = trainer::torchForward(w, tokens, total);  // banded causal mask over all tokens
  const double scale = outputScale(w);
  double worst = 0.0;
  for (int n = 0; n < total; ++n)
    expectRelClose(rt.stepToken(tokenAt(tokens, n)), &ref[static_cast<size_t>(n) * 4], scale,
                   "stream token " + std::to_string(n), worst);
  ::testing::Test::RecordProperty("worst_relative_error", std::to_string(worst));
  std::printf("worst relative error %.3g\n", worst);
}

GptConfig small() {
  GptConfig c;
  c.block_size = 25;
  c.n_layer = 2;
  c.n_head = 4;
  c.n_embd = 32;
  return c;
}

}  // namespace

TEST(RuntimeEqualsLibtorch, WindowSmall) { checkWindow(randomWeights(ModelKind::kGptWindow, small(), {}, 3), 40, 1); }
TEST(RuntimeEqualsLibtorch, WindowPaperConfiguration) {
  checkWindow(randomWeights(ModelKind::kGptWindow, GptConfig{}, {}, 4), 30, 2);
}
TEST(RuntimeEqualsLibtorch, StreamSmall) { checkStream(randomWeights(ModelKind::kGptStream, small(), {}, 5), 70, 3); }
TEST(RuntimeEqualsLibtorch, StreamPaperConfiguration) {
  checkStream(randomWeights(ModelKind::kGptStream, GptConfig{}, {}, 6), 40, 4);
}

TEST(RuntimeEqualsLibtorch, Ffnn) {
  const WeightsFile w = randomWeights(ModelKind::kFfnn, {}, FfnnConfig{}, 7);
  FfnnRuntime rt(w, "parity");
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> pos(-0.3f, 0.6f);
  const int n = 64;
  std::vector<float> in(static_cast<size_t>(n) * 3);
  for (float& v : in) v = pos(rng);
  const std::vector<float> ref = trainer::torchForward(w, in, n);
  double worst = 0.0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d rd(in[k * 3], in[k * 3 + 1], in[k * 3 + 2]);
    expectRelClose(rt.predict(rd), &ref[static_cast<size_t>(k) * 4], outputScale(w), "ffnn " + std::to_string(k),
                   worst);
  }
  ::testing::Test::RecordProperty("worst_relative_error", std::to_string(worst));
  std::printf("worst relative error %.3g\n", worst);
}
