// Eigen runtime of the Kinematics Transformer and the FFNN: token assembly and masking, causality, the window
// variant's KV cache and sliding recompute against a full recompute, the stream variant's rolling cache against a
// banded full recompute, the FFNN against a direct evaluation, loader errors naming the file; a refused input or a
// non-finite prediction leaves no trace in the history (window filling and sliding, stream).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "kt_inverse/ffnn_runtime.hpp"
#include "kt_inverse/gpt_runtime.hpp"
#include "kt_inverse/random_weights.hpp"
#include "kt_inverse/tension_predictor.hpp"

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

// ---- a step that fails leaves no trace (prediction_error.hpp) ----
namespace {

// Runs `tokens` through `clean` and through `poisoned`, which is also given `poison` (refused with E) before each
// step in `at`; from then on both must give bit-identical outputs and count the same tokens.
template <class E>
void expectNoTrace(GptRuntime& clean, GptRuntime& poisoned, const Eigen::MatrixXf& tokens, std::vector<int> at,
                   const TokenVector& poison, const std::string& what) {
  for (int n = 0; n < tokens.cols(); ++n) {
    for (int p : at)
      if (p == n) {
        EXPECT_THROW(poisoned.stepToken(poison), E) << what << ", poison before step " << n;
        EXPECT_THROW(poisoned.stepToken(poison), E) << what << ", second poison before step " << n;
      }
    const TokenVector t = tokens.col(n);
    const Eigen::Vector4d y = clean.stepToken(t);
    EXPECT_TRUE(y.allFinite()) << what << ", step " << n;
    EXPECT_EQ(y, poisoned.stepToken(t)) << what << ", step " << n;
    EXPECT_EQ(clean.tokensSeen(), poisoned.tokensSeen()) << what;
  }
}

// The good tokens of the rollback tests: r_d.x exactly at its normalisation mean (normalised exactly 0).
constexpr float kPinnedMean = 0.25f;
Eigen::MatrixXf pinnedTokens(int n, unsigned seed) {
  Eigen::MatrixXf t = randomTokens(n, seed);
  t.row(7).setConstant(kPinnedMean);
  return t;
}

// Finite weights under which an accepted input overflows inside the model: the embedding column of r_d.x is 1e37,
// so r_d.x 100 standard deviations from its mean embeds to inf (and the LayerNorm then gives NaN everywhere), while
// the pinned tokens (normalised r_d.x = 0) see an ordinary model.
WeightsFile overflowProneWeights(ModelKind kind, const GptConfig& c) {
  WeightsFile w = randomWeights(kind, c, FfnnConfig{}, 17);
  for (auto& t : w.tensors) {
    if (t.name == "tok_emb.weight")
      for (uint32_t row = 0; row < t.shape[0]; ++row) t.data[row * t.shape[1] + 7] = 1e37f;
    if (t.name == "norm.input_mean") t.data[7] = kPinnedMean;
    if (t.name == "norm.input_std") t.data[7] = 0.1f;
  }
  return w;
}

}  // namespace

TEST(GptRuntime, HugeGoalIsRefusedAndLeavesNoTrace) {
  TokenVector poison = makeToken(Eigen::Vector3d(0.3, 0.0, 0.0), Eigen::Vector4d(5, 5, 5, 5),
                                 Eigen::Vector3d(1e38, 0.0, 0.0));  // finite, but overflows float once normalised
  const Eigen::MatrixXf tokens = randomTokens(16, 31);
  {
    GptRuntime clean = makeRuntime(ModelKind::kGptWindow, 6), poisoned = makeRuntime(ModelKind::kGptWindow, 6);
    // Before the first step, while the window fills, at the first slide and while it slides.
    expectNoTrace<std::invalid_argument>(clean, poisoned, tokens, {0, 3, 6, 10}, poison, "window");
  }
  {
    GptRuntime clean = makeRuntime(ModelKind::kGptStream, 7), poisoned = makeRuntime(ModelKind::kGptStream, 7);
    expectNoTrace<std::invalid_argument>(clean, poisoned, tokens, {0, 3, 7, 12}, poison, "stream");
  }
  GptRuntime rt = makeRuntime(ModelKind::kGptStream, 7);
  try {
    rt.stepToken(poison);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("r_d.x = 1e+38"), std::string::npos) << e.what();
  }
  poison[3] = std::numeric_limits<float>::quiet_NaN();  // and a non-finite input
  EXPECT_THROW(rt.stepToken(poison), std::invalid_argument);
  EXPECT_EQ(rt.tokensSeen(), 0);
}

TEST(GptRuntime, NonFinitePredictionIsRolledBack) {
  const Eigen::MatrixXf tokens = pinnedTokens(16, 41);
  TokenVector poison = tokens.col(0);
  poison[7] = kPinnedMean + 10.0f;  // normalised 100: accepted input, inf inside the model
  for (auto [kind, bs, at] : {std::tuple<ModelKind, int, std::vector<int>>{ModelKind::kGptWindow, 6, {0, 3, 6, 10}},
                              {ModelKind::kGptStream, 7, {0, 3, 7, 12}}}) {
    const WeightsFile w = overflowProneWeights(kind, smallConfig(bs));
    GptRuntime clean(w, "clean"), poisoned(w, "poisoned");
    expectNoTrace<NonFinitePrediction>(clean, poisoned, tokens, at, poison, "kind " + std::to_string(int(kind)));
  }
}

TEST(FfnnRuntime, RefusedAndNonFiniteSteps) {
  FfnnConfig c;
  c.hidden = 16;
  WeightsFile w = randomWeights(ModelKind::kFfnn, GptConfig{}, c, 4);
  for (auto& t : w.tensors) {
    if (t.name == "fc.0.weight")
      for (uint32_t row = 0; row < t.shape[0]; ++row) t.data[row * t.shape[1]] = 1e37f;
    if (t.name == "norm.input_mean") t.data[0] = kPinnedMean;
    if (t.name == "norm.input_std") t.data[0] = 0.1f;
  }
  FfnnRuntime rt(w, "ffnn");
  const Eigen::Vector3d good(kPinnedMean, 0.1, -0.1);
  const Eigen::Vector4d expected = rt.predict(good);
  EXPECT_TRUE(expected.allFinite());
  EXPECT_THROW(rt.predict(Eigen::Vector3d(1e38, 0.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(rt.predict(Eigen::Vector3d(kPinnedMean + 10.0, 0.0, 0.0)), NonFinitePrediction);
  EXPECT_EQ(rt.predict(good), expected);
}

TEST(TensionPredictor, FailedPredictionsLeaveTheHistoryAsItWas) {
  for (auto kind : {ModelKind::kGptWindow, ModelKind::kGptStream, ModelKind::kFfnn}) {
    const WeightsFile w = randomWeights(kind, smallConfig(5), FfnnConfig{}, 9);
    auto clean = makePredictor(w, "clean"), poisoned = makePredictor(w, "poisoned");
    const Eigen::MatrixXf tokens = randomTokens(12, 5);
    for (int n = 0; n < 12; ++n) {
      const Eigen::Vector3d r = tokens.col(n).head<3>().cast<double>();
      const Eigen::Vector4d T = tokens.col(n).segment<4>(3).cast<double>();
      const Eigen::Vector3d rd = tokens.col(n).segment<3>(7).cast<double>();
      if (n % 4 == 1) {
        EXPECT_THROW(poisoned->predict(r, T, Eigen::Vector3d(0.0, 1e38, 0.0)), std::invalid_argument);
        EXPECT_THROW(poisoned->predict(r, T, Eigen::Vector3d(0.0, 1e300, 0.0)), std::invalid_argument);
        EXPECT_THROW(poisoned->predict(r, Eigen::Vector4d::Constant(NAN), rd), std::invalid_argument);
      }
      EXPECT_EQ(clean->predict(r, T, rd), poisoned->predict(r, T, rd)) << "kind " << int(kind) << " step " << n;
    }
  }
}
