// Eigen runtime of the Kinematics Transformer and the FFNN: token assembly and masking, causality, the window
// variant's KV cache and sliding recompute against a full recompute, the stream variant's rolling cache against a
// banded full recompute, the FFNN against a direct evaluation, loader errors naming the file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include "kt_inverse/ffnn_runtime.hpp"
#include "kt_inverse/gpt_runtime.hpp"
#include "kt_inverse/random_weights.hpp"

using namespace kt_inverse;

namespace {

GptConfig smallConfig(int block = 6) {
  GptConfig c;
  c.block_size = block;
  c.n_layer = 2;
  c.n_head = 4;
  c.n_embd = 32;
  return c;
}

// Seeded raw tokens [14 x n] with plausible magnitudes (m, N); the T_d rows hold garbage that must be masked.
Eigen::MatrixXf randomTokens(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-0.3f, 0.6f), ten(0.0f, 10.0f), junk(-100.0f, 100.0f);
  Eigen::MatrixXf t(14, n);
  for (int c = 0; c < n; ++c) {
    for (int i = 0; i < 3; ++i) t(i, c) = pos(rng);
    for (int i = 3; i < 7; ++i) t(i, c) = ten(rng);
    for (int i = 7; i < 10; ++i) t(i, c) = pos(rng);
    for (int i = 10; i < 14; ++i) t(i, c) = junk(rng);
  }
  return t;
}

void expectClose(const Eigen::Vector4d& a, const Eigen::VectorXf& b, double tol, const std::string& what) {
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(a[i], b[i], tol * (1.0 + std::abs(b[i]))) << what << " output " << i;
}

GptRuntime makeRuntime(ModelKind kind, int block = 6, unsigned seed = 11) {
  return GptRuntime(randomWeights(kind, smallConfig(block), FfnnConfig{}, seed), "test");
}

}  // namespace

TEST(Token, AssemblyAndMasking) {
  const Eigen::Vector3d r(0.1, 0.2, 0.3), rd(0.4, 0.5, 0.6);
  const Eigen::Vector4d T(1, 2, 3, 4);
  const TokenVector t = makeToken(r, T, rd);
  TokenVector expected;
  expected << 0.1f, 0.2f, 0.3f, 1, 2, 3, 4, 0.4f, 0.5f, 0.6f, 0, 0, 0, 0;
  EXPECT_EQ(t, expected);

  const WeightsFile w = randomWeights(ModelKind::kGptWindow, smallConfig(), FfnnConfig{}, 5);
  GptRuntime rt(w, "test");
  TokenVector raw = t;
  raw.tail<4>() << 7, -8, 9, 1e6f;  // whatever is in T_d must not matter
  const TokenVector n = rt.normalizeToken(raw);
  const NamedTensor& mean = *w.find("norm.input_mean");
  const NamedTensor& stdv = *w.find("norm.input_std");
  for (int i = 0; i < 10; ++i) EXPECT_NEAR(n[i], (raw[i] - mean.data[i]) / stdv.data[i], 1e-6f) << i;
  for (int i = 10; i < 14; ++i) EXPECT_EQ(n[i], 0.0f) << i;

  // Masked entries change nothing, in the stream and in the recompute.
  GptRuntime a(w, "a"), b(w, "b");
  for (int k = 0; k < 9; ++k) {
    TokenVector junk = t;
    junk.tail<4>().setConstant(static_cast<float>(k * 31 - 50));
    EXPECT_EQ(a.stepToken(t), b.stepToken(junk)) << "step " << k;
  }
}

TEST(GptRuntime, CausalBothVariants) {
  for (auto kind : {ModelKind::kGptWindow, ModelKind::kGptStream}) {
    const GptRuntime rt = makeRuntime(kind);
    const Eigen::MatrixXf tokens = randomTokens(6, 3);
    const Eigen::MatrixXf ref = rt.forwardWindow(tokens);
    for (int k = 0; k < 6; ++k) {
      Eigen::MatrixXf changed = tokens;
      changed.col(k) = randomTokens(1, 100 + k).col(0);
      const Eigen::MatrixXf out = rt.forwardWindow(changed);
      for (int c = 0; c < k; ++c)
        for (int i = 0; i < 4; ++i) EXPECT_NEAR(out(i, c), ref(i, c), 1e-6f) << "kind " << int(kind) << " k " << k;
      EXPECT_GT((out.col(k) - ref.col(k)).norm(), 1e-4f) << "changing token " << k << " must change its output";
    }
    // And the streamed outputs: from step 10 on, s2 gets other tokens; the first 10 outputs stay bit for bit.
    GptRuntime s1 = makeRuntime(kind), s2 = makeRuntime(kind);
    const Eigen::MatrixXf other = randomTokens(20, 9);
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector4d y1 = s1.stepToken(tokens.col(k % 6));
      const Eigen::Vector4d y2 = s2.stepToken(k < 10 ? Eigen::MatrixXf(tokens.col(k % 6)) : other.col(k));
      if (k < 10)
        EXPECT_EQ(y1, y2) << "step " << k;
      else
        EXPECT_NE(y1, y2) << "step " << k;
    }
  }
}

TEST(GptRuntime, WindowStreamedEqualsFullRecompute) {
  const int bs = 6;
  GptRuntime rt = makeRuntime(ModelKind::kGptWindow, bs);
  const Eigen::MatrixXf tokens = randomTokens(25, 4);
  for (int round = 0; round < 2; ++round) {  // and again after reset()
    rt.reset();
    for (int n = 0; n < 25; ++n) {
      const Eigen::Vector4d y = rt.stepToken(tokens.col(n));
      const int first = std::max(0, n - bs + 1);
      const Eigen::MatrixXf full = rt.forwardWindow(tokens.middleCols(first, n - first + 1));
      expectClose(y, full.col(full.cols() - 1), 2e-5,
                  (n < bs ? "filling, step " : "sliding, step ") + std::to_string(n));
    }
    EXPECT_EQ(rt.tokensSeen(), 25);
  }
  EXPECT_THROW(rt.forwardWindow(tokens), std::invalid_argument);  // more than block_size tokens
}

TEST(GptRuntime, StreamRollingCacheEqualsBandedRecompute) {
  const int bs = 7;
  GptRuntime rt = makeRuntime(ModelKind::kGptStream, bs, 21);
  const Eigen::MatrixXf tokens = randomTokens(100, 8);
  const Eigen::MatrixXf full = rt.forwardWindow(tokens);
  for (int n = 0; n < 100; ++n)
    expectClose(rt.stepToken(tokens.col(n)), full.col(n), 2e-5, "step " + std::to_string(n));
  // The band: a token more than block_size - 1 steps back has no influence at all.
  Eigen::MatrixXf changed = tokens;
  changed.col(50) = randomTokens(1, 77).col(0);
  const Eigen::MatrixXf out = rt.forwardWindow(changed);
  // Token 50 reaches position 50 + n_layer * (bs - 1) through the layers, nothing later.
  const int reach = 50 + 2 * (bs - 1);
  EXPECT_GT((out.col(reach) - full.col(reach)).norm(), 1e-6f);
  for (int c = reach + 1; c < 100; ++c) EXPECT_LE((out.col(c) - full.col(c)).norm(), 1e-5f) << c;
}

TEST(GptRuntime, AlibiSlopes) {
  EXPECT_DOUBLE_EQ(alibiSlope(0, 8), 0.5);
  EXPECT_DOUBLE_EQ(alibiSlope(7, 8), 1.0 / 256);
  EXPECT_DOUBLE_EQ(alibiSlope(1, 4), 1.0 / 16);
}

TEST(GptRuntime, PaperConfigurationRuns) {
  GptConfig c;  // 12 x 128 x 8, window 25
  GptRuntime rt(randomWeights(ModelKind::kGptWindow, c, FfnnConfig{}, 2), "paper");
  const Eigen::MatrixXf tokens = randomTokens(27, 6);
  Eigen::Vector4d y;
  for (int n = 0; n < 27; ++n) y = rt.stepToken(tokens.col(n));
  expectClose(y, rt.forwardWindow(tokens.rightCols(25)).col(24), 1e-4, "paper window after sliding");
}

TEST(GptRuntime, LoaderErrorsNameTheFile) {
  const std::string p = ::testing::TempDir() + "kt_gpt_runtime_bad.ktw";
  WeightsFile w = randomWeights(ModelKind::kGptWindow, smallConfig(), FfnnConfig{}, 1);
  for (auto& t : w.tensors)
    if (t.name == "blocks.0.attn.qkv.weight") t.shape = {32, 96};
  writeWeights(p, w);
  try {
    GptRuntime::load(p);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(p), std::string::npos) << m;
    EXPECT_NE(m.find("blocks.0.attn.qkv.weight"), std::string::npos) << m;
  }
  EXPECT_THROW(FfnnRuntime::load(p), std::runtime_error);  // a GPT file is not an FFNN
  std::remove(p.c_str());
  EXPECT_THROW(GptRuntime::load(p), std::runtime_error);  // missing
}

TEST(FfnnRuntime, MatchesDirectEvaluation) {
  FfnnConfig c;
  c.hidden = 16;
  c.hidden_layers = 3;
  const WeightsFile w = randomWeights(ModelKind::kFfnn, GptConfig{}, c, 4);
  const std::string p = ::testing::TempDir() + "kt_ffnn.ktw";
  writeWeights(p, w);
  FfnnRuntime rt = FfnnRuntime::load(p);
  std::remove(p.c_str());
  auto get = [&w](const std::string& n) { return w.find(n)->data; };
  const Eigen::Vector3d rd(0.2, -0.1, 0.15);
  std::vector<double> x(3);
  for (int i = 0; i < 3; ++i) x[i] = (rd[i] - get("norm.input_mean")[i]) / get("norm.input_std")[i];
  for (int k = 0; k <= c.hidden_layers; ++k) {
    const auto W = get("fc." + std::to_string(k) + ".weight");
    const auto b = get("fc." + std::to_string(k) + ".bias");
    std::vector<double> y(b.size());
    for (std::size_t o = 0; o < b.size(); ++o) {
      double s = b[o];
      for (std::size_t i = 0; i < x.size(); ++i) s += W[o * x.size() + i] * x[i];
      y[o] = k < c.hidden_layers ? std::max(0.0, s) : s;
    }
    x = y;
  }
  const Eigen::Vector4d T = rt.predict(rd);
  for (int i = 0; i < 4; ++i) {
    const double expected = x[i] * get("norm.output_std")[i] + get("norm.output_mean")[i];
    EXPECT_NEAR(T[i], expected, 1e-5 * (1 + std::abs(expected))) << i;
  }
}
