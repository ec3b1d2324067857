// Small building blocks shared by the Eigen runtimes (private to kt_inverse).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__AVX2__)
#include <immintrin.h>
#define KT_INVERSE_AVX2_DISPATCH 1
#endif
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "kt_inverse/gpt_runtime.hpp"
#include "kt_inverse/prediction_error.hpp"
#include "kt_inverse/weights_file.hpp"

namespace kt_inverse {
namespace detail {

// A validated tensor as a row-major [shape[0], shape[1]] matrix / a vector.
inline RowMatrixXf mapMatrix(const WeightsFile& w, const std::string& name) {
  const NamedTensor& t = *w.find(name);
  return Eigen::Map<const RowMatrixXf>(t.data.data(), t.shape[0], t.shape[1]);
}
inline Eigen::VectorXf copyVector(const WeightsFile& w, const std::string& name) {
  const NamedTensor& t = *w.find(name);
  return Eigen::Map<const Eigen::VectorXf>(t.data.data(), static_cast<Eigen::Index>(t.data.size()));
}

// Throws std::invalid_argument unless each of the n normalised inputs is finite and within kMaxNormalizedInput
// (prediction_error.hpp); the message names the feature and its raw value. No allocation when they are.
inline void requireModelInput(const float* normalized, const float* raw, const char* const* names, int n) {
  for (int i = 0; i < n; ++i) {
    if (std::abs(normalized[i]) <= kMaxNormalizedInput) continue;
    char m[256];
    std::snprintf(m, sizeof m, "model input %s = %g is outside the range the model accepts (normalised %g, at most %g)",
                  names[i], static_cast<double>(raw[i]), static_cast<double>(normalized[i]),
                  static_cast<double>(kMaxNormalizedInput));
    throw std::invalid_argument(m);
  }
}

// LayerNorm over n values (biased variance, eps 1e-5, as torch.nn.LayerNorm); in and out may alias.
inline void layerNorm(const float* in, int n, const Eigen::VectorXf& g, const Eigen::VectorXf& b, float* out) {
  Eigen::Map<const Eigen::ArrayXf> x(in, n);
  const float mean = x.sum() / static_cast<float>(n);
  const float var = (x - mean).square().sum() / static_cast<float>(n);
  const float inv = 1.0f / std::sqrt(var + 1e-5f);
  Eigen::Map<Eigen::ArrayXf>(out, n) = (x - mean) * inv * g.array() + b.array();
}

// erf in float: Eigen's 13/8-degree rational approximation (accurate to a couple of ulp on [-4, 4], +-1 outside),
// written as a plain loop body so that the compiler vectorises geluInPlace.
inline float erfFloat(float a) {
  const float x = std::min(std::max(a, -4.0f), 4.0f);
  const float x2 = x * x;
  float p = x2 * -2.72614225801306e-10f + 2.77068142495902e-08f;
  p = x2 * p + -2.10102402082508e-06f;
  p = x2 * p + -5.69250639462346e-05f;
  p = x2 * p + -7.34990630326855e-04f;
  p = x2 * p + -2.95459980854025e-03f;
  p = x2 * p + -1.60960333262415e-02f;
  p = x * p;
  float q = x2 * -1.45660718464996e-05f + -2.13374055278905e-04f;
  q = x2 * q + -1.68282697438203e-03f;
  q = x2 * q + -7.37332916720468e-03f;
  q = x2 * q + -1.42647390514189e-02f;
  return p / q;
}

// Exact GELU (torch's default, erf form) in place.
inline void geluInPlace(float* v, int n) {
  for (int i = 0; i < n; ++i) v[i] = 0.5f * v[i] * (1.0f + erfFloat(v[i] * 0.70710678118654752f));
}

// ---- AVX2 + FMA kernels for portable builds ----
// A portable (x86-64 baseline, SSE2) build leaves Eigen 4-wide without FMA. The two products that dominate, the
// window GEMM and the stream/FFNN GEMV, are therefore also written with AVX2/FMA intrinsics in functions compiled for
// that target only (GCC's target attribute) and chosen at run time when the CPU has AVX2 and FMA. Builds that
// already target AVX2 (-march=native, the workspace's KT_NATIVE) use Eigen's own (wider) code instead.
#ifdef KT_INVERSE_AVX2_DISPATCH
inline bool cpuHasAvx2Fma() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
}

// Named accumulators, not arrays: GCC keeps an __m256 array in memory and stores it on every iteration.
#define KT_AVX2_COLUMNS(OP) OP(0) OP(1) OP(2) OP(3) OP(4)
template <int NC, bool Accumulate>
__attribute__((target("avx2,fma"))) inline void gemmBlockAvx2(const float* W, int rows, int k, const float* b,
                                                              const float* X, int ldx, float* Y, int ldy) {
  static_assert(NC >= 1 && NC <= 5, "1 to 5 columns");
  const __m256 b0 = _mm256_loadu_ps(b), b1 = _mm256_loadu_ps(b + 8);
#define KT_INIT(c) __m256 lo##c = b0, hi##c = b1;
  KT_AVX2_COLUMNS(KT_INIT)
#undef KT_INIT
  for (int j = 0; j < k; ++j) {
    const float* w = W + static_cast<long>(j) * rows;
    const __m256 w0 = _mm256_loadu_ps(w), w1 = _mm256_loadu_ps(w + 8);
#define KT_FMA(c)                                                             \
  if constexpr (NC > c) {                                                     \
    const __m256 x = _mm256_broadcast_ss(X + static_cast<long>(c) * ldx + j); \
    lo##c = _mm256_fmadd_ps(w0, x, lo##c);                                    \
    hi##c = _mm256_fmadd_ps(w1, x, hi##c);                                    \
  }
    KT_AVX2_COLUMNS(KT_FMA)
#undef KT_FMA
  }
#define KT_STORE(c)                                         \
  if constexpr (NC > c) {                                   \
    float* y = Y + static_cast<long>(c) * ldy;              \
    if (Accumulate) {                                       \
      lo##c = _mm256_add_ps(_mm256_loadu_ps(y), lo##c);     \
      hi##c = _mm256_add_ps(_mm256_loadu_ps(y + 8), hi##c); \
    }                                                       \
    _mm256_storeu_ps(y, lo##c);                             \
    _mm256_storeu_ps(y + 8, hi##c);                         \
  }
  KT_AVX2_COLUMNS(KT_STORE)
#undef KT_STORE
}
#undef KT_AVX2_COLUMNS

// gemm() below with AVX2: rows % 16 == 0.
template <bool Accumulate>
__attribute__((target("avx2,fma"))) inline void gemmAvx2(const float* W, int rows, int k, const float* bias,
                                                         const float* X, int n, float* Y) {
  for (int r0 = 0; r0 < rows; r0 += 16) {
    int c0 = 0;
    for (; c0 + 5 <= n; c0 += 5)
      gemmBlockAvx2<5, Accumulate>(W + r0, rows, k, bias + r0, X + static_cast<long>(c0) * k, k,
                                   Y + static_cast<long>(c0) * rows + r0, rows);
    const float* Xr = X + static_cast<long>(c0) * k;
    float* Yr = Y + static_cast<long>(c0) * rows + r0;
    switch (n - c0) {
      case 4: gemmBlockAvx2<4, Accumulate>(W + r0, rows, k, bias + r0, Xr, k, Yr, rows); break;
      case 3: gemmBlockAvx2<3, Accumulate>(W + r0, rows, k, bias + r0, Xr, k, Yr, rows); break;
      case 2: gemmBlockAvx2<2, Accumulate>(W + r0, rows, k, bias + r0, Xr, k, Yr, rows); break;
      case 1: gemmBlockAvx2<1, Accumulate>(W + r0, rows, k, bias + r0, Xr, k, Yr, rows); break;
      default: break;
    }
  }
}

// y (+)= W x + b, column-major W [rows, k], rows % 64 == 0: 8 accumulators of 8 rows, each W value read once.
__attribute__((target("avx2,fma"))) inline void gemvAvx2(const float* W, int rows, int k, const float* b,
                                                         const float* x, float* y, bool accumulate) {
  for (int r0 = 0; r0 < rows; r0 += 64) {
#define KT_ROWS(OP) OP(0) OP(1) OP(2) OP(3) OP(4) OP(5) OP(6) OP(7)
#define KT_INIT(i) __m256 a##i = _mm256_loadu_ps(b + r0 + 8 * i);
    KT_ROWS(KT_INIT)
#undef KT_INIT
    for (int j = 0; j < k; ++j) {
      const __m256 xj = _mm256_broadcast_ss(x + j);
      const float* w = W + static_cast<long>(j) * rows + r0;
#define KT_FMA(i) a##i = _mm256_fmadd_ps(_mm256_loadu_ps(w + 8 * i), xj, a##i);
      KT_ROWS(KT_FMA)
#undef KT_FMA
    }
#define KT_STORE(i)                                                            \
  if (accumulate) a##i = _mm256_add_ps(_mm256_loadu_ps(y + r0 + 8 * i), a##i); \
  _mm256_storeu_ps(y + r0 + 8 * i, a##i);
    KT_ROWS(KT_STORE)
#undef KT_STORE
#undef KT_ROWS
  }
}
#endif

// y (+)= W x + b for a column-major W (y must not alias x).
inline void gemv(const Eigen::MatrixXf& W, const Eigen::VectorXf& b, const float* x, float* y, bool accumulate) {
  const int rows = static_cast<int>(W.rows()), k = static_cast<int>(W.cols());
#ifdef KT_INVERSE_AVX2_DISPATCH
  if (rows % 64 == 0 && cpuHasAvx2Fma()) {
    gemvAvx2(W.data(), rows, k, b.data(), x, y, accumulate);
    return;
  }
#endif
  Eigen::Map<Eigen::VectorXf> out(y, rows);
  Eigen::Map<const Eigen::VectorXf> in(x, k);
  if (accumulate)
    out.noalias() += W * in;
  else
    out.noalias() = W * in;
  out += b;
}

// Y[:, 0:n] (+)= W X[:, 0:n] + b for a column-major W [rows, k], X [k, n] (leading dimension k), Y [rows, n]
// (leading dimension rows), without packing W (Eigen's GEMM packs its operands on every call, which for these
// skinny products, n <= 25, costs as much as the multiplication). Register-blocked: 2 SIMD packets of rows x 5
// columns of accumulators (25 = 5 x 5), each column of W read once per 5 columns of X. rows must be a multiple of
// kGemmRowBlock (gemmSupported); the caller falls back to Eigen otherwise.
constexpr int kGemmRowBlock = 2 * Eigen::internal::packet_traits<float>::size;
inline bool gemmSupported(int rows) { return rows % kGemmRowBlock == 0 && rows % 16 == 0; }

template <int NC, bool Accumulate>
inline void gemmBlock(const float* W, int rows, int k, const float* b, const float* X, int ldx, float* Y, int ldy) {
  using V = Eigen::Matrix<float, kGemmRowBlock, 1>;
  const V bias = Eigen::Map<const V>(b);
  V a[NC];
  for (int c = 0; c < NC; ++c) a[c] = bias;
  for (int j = 0; j < k; ++j) {
    const V w = Eigen::Map<const V>(W + static_cast<long>(j) * rows);
    for (int c = 0; c < NC; ++c) a[c] += w * X[static_cast<long>(c) * ldx + j];
  }
  for (int c = 0; c < NC; ++c) {
    Eigen::Map<V> y(Y + static_cast<long>(c) * ldy);
    if (Accumulate)
      y += a[c];
    else
      y = a[c];
  }
}

template <bool Accumulate>
inline void gemm(const Eigen::MatrixXf& Wm, const Eigen::VectorXf& bias, const float* X, int n, float* Y) {
  const int rows = static_cast<int>(Wm.rows()), k = static_cast<int>(Wm.cols());
  const float* W = Wm.data();
#ifdef KT_INVERSE_AVX2_DISPATCH
  if (cpuHasAvx2Fma()) {
    gemmAvx2<Accumulate>(W, rows, k, bias.data(), X, n, Y);
    return;
  }
#endif
  for (int r0 = 0; r0 < rows; r0 += kGemmRowBlock) {
    int c0 = 0;
    for (; c0 + 5 <= n; c0 += 5)
      gemmBlock<5, Accumulate>(W + r0, rows, k, bias.data() + r0, X + static_cast<long>(c0) * k, k,
                               Y + static_cast<long>(c0) * rows + r0, rows);
    const float* Xr = X + static_cast<long>(c0) * k;
    float* Yr = Y + static_cast<long>(c0) * rows + r0;
    switch (n - c0) {
      case 4: gemmBlock<4, Accumulate>(W + r0, rows, k, bias.data() + r0, Xr, k, Yr, rows); break;
      case 3: gemmBlock<3, Accumulate>(W + r0, rows, k, bias.data() + r0, Xr, k, Yr, rows); break;
      case 2: gemmBlock<2, Accumulate>(W + r0, rows, k, bias.data() + r0, Xr, k, Yr, rows); break;
      case 1: gemmBlock<1, Accumulate>(W + r0, rows, k, bias.data() + r0, Xr, k, Yr, rows); break;
      default: break;
    }
  }
}

}  // namespace detail
}  // namespace kt_inverse
