// Small building blocks shared by the Eigen runtimes (private to kt_inverse).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <string>

#include "kt_inverse/gpt_runtime.hpp"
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

// Y[:, 0:n] (+)= W X[:, 0:n] + b for a column-major W [rows, k], X [k, n] (leading dimension k), Y [rows, n]
// (leading dimension rows), without packing W (Eigen's GEMM packs its operands on every call, which for these
// skinny products, n <= 25, costs as much as the multiplication). Register-blocked: 2 SIMD packets of rows x 6
// columns of accumulators, each column of W read once per 6 columns of X. rows must be a multiple of
// kGemmRowBlock (gemmSupported); the caller falls back to Eigen otherwise.
constexpr int kGemmRowBlock = 2 * Eigen::internal::packet_traits<float>::size;
inline bool gemmSupported(int rows) { return rows % kGemmRowBlock == 0; }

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
  for (int r0 = 0; r0 < rows; r0 += kGemmRowBlock) {
    int c0 = 0;
    for (; c0 + 6 <= n; c0 += 6)
      gemmBlock<6, Accumulate>(W + r0, rows, k, bias.data() + r0, X + static_cast<long>(c0) * k, k,
                               Y + static_cast<long>(c0) * rows + r0, rows);
    for (; c0 < n; ++c0)
      gemmBlock<1, Accumulate>(W + r0, rows, k, bias.data() + r0, X + static_cast<long>(c0) * k, k,
                               Y + static_cast<long>(c0) * rows + r0, rows);
  }
}

}  // namespace detail
}  // namespace kt_inverse
