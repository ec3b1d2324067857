// Eigen's GEMM packs its operands into blocks it takes from the stack (alloca) up to this many bytes and from the
// heap above it; the window recompute's blocks (at most 4d x d floats, 256 KiB for d = 128) must come from the stack
// so that step() never allocates. Only this file instantiates these float products.
#define EIGEN_STACK_ALLOCATION_LIMIT (1024 * 1024)

#include "kt_inverse/gpt_runtime.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "nn_kernels.hpp"

namespace kt_inverse {

TokenVector makeToken(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) {
  TokenVector t;
  t << r.cast<float>(), T.cast<float>(), r_d.cast<float>(), Eigen::Vector4f::Zero();
  return t;
}

using detail::copyVector;
using detail::layerNorm;
using detail::mapMatrix;

GptRuntime::GptRuntime(const WeightsFile& w, const std::string& source) {
  validateGptTensors(w, source);
  cfg_ = w.gpt;
  cfg_.positions = w.kind == ModelKind::kGptWindow ? GptConfig::Positions::kLearned : GptConfig::Positions::kAlibi;
  if (cfg_.token_dim != 14 || cfg_.output_dim != 4)
    throw std::runtime_error(source + ": the runtime needs token_dim 14 and output_dim 4, the file has " +
                             std::to_string(cfg_.token_dim) + " and " + std::to_string(cfg_.output_dim));
  d_ = cfg_.n_embd;
  hd_ = d_ / cfg_.n_head;
  scale_ = 1.0f / std::sqrt(static_cast<float>(hd_));
  const int bs = cfg_.block_size;

  tok_w_ = mapMatrix(w, "tok_emb.weight");
  tok_b_ = copyVector(w, "tok_emb.bias");
  if (cfg_.positions == GptConfig::Positions::kLearned) {
    // [block_size, d] row-major is [d, block_size] column-major: column p = position p.
    const NamedTensor& p = *w.find("pos_emb");
    pos_ = Eigen::Map<const Eigen::MatrixXf>(p.data.data(), d_, bs);
  }
  layers_.resize(cfg_.n_layer);
  for (int i = 0; i < cfg_.n_layer; ++i) {
    const std::string b = "blocks." + std::to_string(i) + ".";
    Layer& L = layers_[i];
    L.ln1_w = copyVector(w, b + "ln1.weight");
    L.ln1_b = copyVector(w, b + "ln1.bias");
    L.ln2_w = copyVector(w, b + "ln2.weight");
    L.ln2_b = copyVector(w, b + "ln2.bias");
    L.qkv_w = mapMatrix(w, b + "attn.qkv.weight");
    L.qkv_b = copyVector(w, b + "attn.qkv.bias");
    L.proj_w = mapMatrix(w, b + "attn.proj.weight");
    L.proj_b = copyVector(w, b + "attn.proj.bias");
    L.fc_w = mapMatrix(w, b + "mlp.fc.weight");
    L.fc_b = copyVector(w, b + "mlp.fc.bias");
    L.fc2_w = mapMatrix(w, b + "mlp.proj.weight");
    L.fc2_b = copyVector(w, b + "mlp.proj.bias");
  }
  lnf_w_ = copyVector(w, "ln_f.weight");
  lnf_b_ = copyVector(w, "ln_f.bias");
  head_w_ = mapMatrix(w, "head.weight");
  head_b_ = copyVector(w, "head.bias");
  in_mean_ = copyVector(w, "norm.input_mean");
  in_inv_std_ = copyVector(w, "norm.input_std").cwiseInverse();
  out_mean_ = copyVector(w, "norm.output_mean");
  out_std_ = copyVector(w, "norm.output_std");
  slopes_.assign(cfg_.n_head, 0.0f);
  if (cfg_.positions == GptConfig::Positions::kAlibi)
    for (int h = 0; h < cfg_.n_head; ++h) slopes_[h] = static_cast<float>(alibiSlope(h, cfg_.n_head));

  tokens_ = Eigen::MatrixXf::Zero(14, bs);
  if (cfg_.positions == GptConfig::Positions::kLearned) staged_ = Eigen::MatrixXf::Zero(14, bs);
  K_.assign(cfg_.n_layer, Eigen::MatrixXf::Zero(d_, bs));
  V_.assign(cfg_.n_layer, Eigen::MatrixXf::Zero(d_, bs));
  x_.setZero(d_);
  h_.setZero(d_);
  qkv_.setZero(3 * d_);
  a_.setZero(d_);
  m_.setZero(4 * d_);
  y_.setZero(4);
  if (cfg_.positions == GptConfig::Positions::kLearned) {
    X_.setZero(d_, bs);
    H_.setZero(d_, bs);
    QKV_.setZero(3 * d_, bs);
    A_.setZero(d_, bs);
    M_.setZero(4 * d_, bs);
  }
  scores_.setZero(bs);
  reset();
}

GptRuntime GptRuntime::load(const std::string& path) { return GptRuntime(readWeights(path), path); }

void GptRuntime::reset() { seen_ = 0; }

TokenVector GptRuntime::normalizeToken(const TokenVector& raw) const {
  static const char* const kFeatures[10] = {"r.x", "r.y", "r.z", "T1", "T2", "T3", "T4", "r_d.x", "r_d.y", "r_d.z"};
  TokenVector t;
  t.head<10>() = (raw.head<10>() - in_mean_).cwiseProduct(in_inv_std_);
  t.tail<4>().setZero();
  detail::requireModelInput(t.data(), raw.data(), kFeatures, 10);
  return t;
}

Eigen::Vector4d GptRuntime::step(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) {
  return stepToken(makeToken(r, T, r_d));
}

// Nothing a committed step reads is written before the commit (++seen_, the staged window swapped in): the window's
// position seen_ and the stream's ring slot seen_ % block_size (the token block_size steps back, out of every later
// step's band) are free until then, and the sliding window is recomputed from a staged copy.
Eigen::Vector4d GptRuntime::stepToken(const TokenVector& raw) {
  const int bs = cfg_.block_size;
  const TokenVector t = normalizeToken(raw);
  Eigen::Vector4d out;
  if (cfg_.positions == GptConfig::Positions::kLearned) {
    if (seen_ < bs) {
      const int p = static_cast<int>(seen_);
      tokens_.col(p) = t;
      x_.noalias() = tok_w_ * t;
      x_ += tok_b_ + pos_.col(p);
      stepIncremental(p, p + 1);
      finish(x_.data(), out);
      requireFinite(out, p);
    } else {
      // Slide: drop the oldest token; every position changes, recompute the window.
      staged_.leftCols(bs - 1) = tokens_.rightCols(bs - 1);
      staged_.col(bs - 1) = t;
      recomputeWindow(staged_);
      finish(x_.data(), out);
      requireFinite(out, -1);
      tokens_.swap(staged_);
    }
  } else {
    const int slot = static_cast<int>(seen_ % bs);
    x_.noalias() = tok_w_ * t;
    x_ += tok_b_;
    stepIncremental(slot, static_cast<int>(std::min<long>(seen_ + 1, bs)));
    finish(x_.data(), out);
    requireFinite(out, slot);
  }
  ++seen_;
  return out;
}

// The prediction and, for an incremental step, the keys and values it adds to every layer's cache at cacheSlot
// (-1: none) must be finite; otherwise the uncommitted step is dropped.
void GptRuntime::requireFinite(const Eigen::Vector4d& out, int cacheSlot) const {
  bool finite = out.allFinite();
  for (int l = 0; finite && cacheSlot >= 0 && l < cfg_.n_layer; ++l)
    finite = K_[l].col(cacheSlot).allFinite() && V_[l].col(cacheSlot).allFinite();
  if (!finite)
    throw NonFinitePrediction("the model produced a non-finite " +
                              std::string(out.allFinite() ? "key/value" : "prediction") + " at step " +
                              std::to_string(seen_) + "; the step was rolled back");
}

// Head dimension 16 (the paper's 128 / 8) as a compile-time size: the 16-float dot products and updates inline.
template <class SlotOf>
void GptRuntime::attend(const float* q, const Eigen::MatrixXf& K, const Eigen::MatrixXf& V, int kOffset, int vOffset,
                        int keys, SlotOf slotOf, float* out) {
  if (hd_ == 16)
    attendOne<16>(q, K, V, kOffset, vOffset, keys, slotOf, out);
  else
    attendOne<Eigen::Dynamic>(q, K, V, kOffset, vOffset, keys, slotOf, out);
}

template <int HD, class SlotOf>
void GptRuntime::attendOne(const float* qkv, const Eigen::MatrixXf& K, const Eigen::MatrixXf& V, int kOffset,
                           int vOffset, int keys, SlotOf slotOf, float* out) {
  using Vec = Eigen::Matrix<float, HD, 1>;
  for (int h = 0; h < cfg_.n_head; ++h) {
    const int o = h * hd_;
    Eigen::Map<const Vec> q(qkv + o, hd_);
    const float slope = slopes_[h];
    float mx = -INFINITY;
    for (int k = 0; k < keys; ++k) {
      const int c = slotOf(k);
      const float s =
          q.dot(Eigen::Map<const Vec>(K.col(c).data() + kOffset + o, hd_)) * scale_ - slope * static_cast<float>(k);
      scores_[k] = s;
      mx = std::max(mx, s);
    }
    float sum = 0.0f;
    for (int k = 0; k < keys; ++k) {
      scores_[k] = std::exp(scores_[k] - mx);
      sum += scores_[k];
    }
    const float inv = 1.0f / sum;
    Vec acc = Vec::Zero(hd_);
    for (int k = 0; k < keys; ++k)
      acc += (scores_[k] * inv) * Eigen::Map<const Vec>(V.col(slotOf(k)).data() + vOffset + o, hd_);
    Eigen::Map<Vec>(out + o, hd_) = acc;
  }
}

// x_ holds the embedded token; `slot` is its KV-cache column, `keys` the number of visible tokens (itself
// included) at distances 0 .. keys-1: column (slot - k) mod block_size.
void GptRuntime::stepIncremental(int slot, int keys) {
  const int bs = cfg_.block_size;
  auto slotOf = [slot, bs](int k) { return (slot - k + bs) % bs; };
  for (int l = 0; l < cfg_.n_layer; ++l) {
    Layer& L = layers_[l];
    layerNorm(x_.data(), d_, L.ln1_w, L.ln1_b, h_.data());
    detail::gemv(L.qkv_w, L.qkv_b, h_.data(), qkv_.data(), false);
    K_[l].col(slot) = qkv_.segment(d_, d_);
    V_[l].col(slot) = qkv_.segment(2 * d_, d_);
    attend(qkv_.data(), K_[l], V_[l], 0, 0, keys, slotOf, a_.data());
    detail::gemv(L.proj_w, L.proj_b, a_.data(), x_.data(), true);
    layerNorm(x_.data(), d_, L.ln2_w, L.ln2_b, h_.data());
    detail::gemv(L.fc_w, L.fc_b, h_.data(), m_.data(), false);
    detail::geluInPlace(m_.data(), 4 * d_);
    detail::gemv(L.fc2_w, L.fc2_b, m_.data(), x_.data(), true);
  }
}

// out (+)= W in + b over all block_size columns.
void GptRuntime::linear(const Eigen::MatrixXf& W, const Eigen::VectorXf& b, const Eigen::MatrixXf& in,
                        Eigen::MatrixXf& out, bool accumulate) {
  const int n = static_cast<int>(in.cols());
  if (detail::gemmSupported(static_cast<int>(W.rows()))) {
    if (accumulate)
      detail::gemm<true>(W, b, in.data(), n, out.data());
    else
      detail::gemm<false>(W, b, in.data(), n, out.data());
    return;
  }
  if (accumulate)
    out.noalias() += W * in;
  else
    out.noalias() = W * in;
  out.colwise() += b;
}

// Full window (block_size normalised tokens at positions 0 .. block_size-1); leaves the newest token's residual in
// x_.
void GptRuntime::recomputeWindow(const Eigen::MatrixXf& window) {
  const int n = cfg_.block_size;
  X_.noalias() = tok_w_ * window;
  X_.colwise() += tok_b_;
  X_ += pos_;
  for (int l = 0; l < cfg_.n_layer; ++l) {
    Layer& L = layers_[l];
    const bool last = l + 1 == cfg_.n_layer;
    for (int c = 0; c < n; ++c) layerNorm(X_.col(c).data(), d_, L.ln1_w, L.ln1_b, H_.col(c).data());
    linear(L.qkv_w, L.qkv_b, H_, QKV_, false);
    if (!last) {
      for (int i = 0; i < n; ++i)
        attend(
            QKV_.col(i).data(), QKV_, QKV_, d_, 2 * d_, i + 1, [i](int k) { return i - k; }, A_.col(i).data());
      linear(L.proj_w, L.proj_b, A_, X_, true);
      for (int c = 0; c < n; ++c) layerNorm(X_.col(c).data(), d_, L.ln2_w, L.ln2_b, H_.col(c).data());
      linear(L.fc_w, L.fc_b, H_, M_, false);
      detail::geluInPlace(M_.data(), 4 * d_ * n);
      linear(L.fc2_w, L.fc2_b, M_, X_, true);
    } else {
      // Only the newest token's output is needed: carry just its column past attention.
      const int i = n - 1;
      attend(
          QKV_.col(i).data(), QKV_, QKV_, d_, 2 * d_, n, [i](int k) { return i - k; }, a_.data());
      x_ = X_.col(i);
      detail::gemv(L.proj_w, L.proj_b, a_.data(), x_.data(), true);
      layerNorm(x_.data(), d_, L.ln2_w, L.ln2_b, h_.data());
      detail::gemv(L.fc_w, L.fc_b, h_.data(), m_.data(), false);
      detail::geluInPlace(m_.data(), 4 * d_);
      detail::gemv(L.fc2_w, L.fc2_b, m_.data(), x_.data(), true);
    }
  }
}

void GptRuntime::finish(const float* x, Eigen::Vector4d& out) {
  layerNorm(x, d_, lnf_w_, lnf_b_, h_.data());
  y_.noalias() = head_w_ * h_;
  y_ += head_b_;
  out = (y_.cwiseProduct(out_std_) + out_mean_).cast<double>();
}

Eigen::MatrixXf GptRuntime::forwardWindow(const Eigen::MatrixXf& tokens) const {
  if (tokens.rows() != 14) throw std::invalid_argument("forwardWindow: tokens must have 14 rows");
  const int n = static_cast<int>(tokens.cols());
  const int bs = cfg_.block_size;
  const bool learned = cfg_.positions == GptConfig::Positions::kLearned;
  if (learned && n > bs)
    throw std::invalid_argument("forwardWindow: the window variant sees at most block_size = " + std::to_string(bs) +
                                " tokens, got " + std::to_string(n));
  Eigen::MatrixXf T(14, n);
  for (int c = 0; c < n; ++c) T.col(c) = normalizeToken(tokens.col(c));
  Eigen::MatrixXf X = tok_w_ * T;
  X.colwise() += tok_b_;
  if (learned) X += pos_.leftCols(n);
  Eigen::MatrixXf H(d_, n), A(d_, n);
  auto ln = [n](const Eigen::MatrixXf& in, const Eigen::VectorXf& g, const Eigen::VectorXf& b) {
    Eigen::MatrixXf out(in.rows(), n);
    for (int c = 0; c < n; ++c) {
      const Eigen::ArrayXf x = in.col(c).array();
      const float mean = x.mean();
      const float var = (x - mean).square().mean();
      out.col(c) = ((x - mean) / std::sqrt(var + 1e-5f) * g.array() + b.array()).matrix();
    }
    return out;
  };
  for (const Layer& L : layers_) {
    H = ln(X, L.ln1_w, L.ln1_b);
    Eigen::MatrixXf QKV = L.qkv_w * H;
    QKV.colwise() += L.qkv_b;
    for (int i = 0; i < n; ++i) {
      const int first = std::max(0, i - bs + 1);  // banded (stream); the window variant has n <= bs
      for (int h = 0; h < cfg_.n_head; ++h) {
        const int o = h * hd_;
        Eigen::VectorXf s(i - first + 1);
        for (int j = first; j <= i; ++j)
          s[j - first] = QKV.col(i).segment(o, hd_).dot(QKV.col(j).segment(d_ + o, hd_)) * scale_ -
                         slopes_[h] * static_cast<float>(i - j);
        const Eigen::VectorXf p = (s.array() - s.maxCoeff()).exp().matrix();
        const Eigen::VectorXf pn = p / p.sum();
        Eigen::VectorXf acc = Eigen::VectorXf::Zero(hd_);
        for (int j = first; j <= i; ++j) acc += pn[j - first] * QKV.col(j).segment(2 * d_ + o, hd_);
        A.col(i).segment(o, hd_) = acc;
      }
    }
    X += L.proj_w * A;
    X.colwise() += L.proj_b;
    H = ln(X, L.ln2_w, L.ln2_b);
    Eigen::MatrixXf M = L.fc_w * H;
    M.colwise() += L.fc_b;
    M = M.unaryExpr([](float v) { return 0.5f * v * (1.0f + std::erf(v * 0.70710678118654752f)); });
    X += L.fc2_w * M;
    X.colwise() += L.fc2_b;
  }
  Eigen::MatrixXf Y = head_w_ * ln(X, lnf_w_, lnf_b_);
  Y.colwise() += head_b_;
  for (int c = 0; c < n; ++c) Y.col(c) = Y.col(c).cwiseProduct(out_std_) + out_mean_;
  return Y;
}

}  // namespace kt_inverse
