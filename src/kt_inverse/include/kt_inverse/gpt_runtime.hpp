// Eigen inference of the Kinematics Transformer (the GPT of model_config.hpp), one waypoint at a time.
// Float storage and float compute; no libtorch, no ROS; no heap allocation inside a successful step().
//
// Window variant (kind kGptWindow, learned absolute positions, the paper's model): while the window fills, each
// step is one incremental token with a KV cache (position = number of tokens seen); once block_size tokens are in
// the window it slides and every token's position changes, so each later step recomputes the whole window
// (matrix-matrix products; in the last layer only the newest token is carried past attention).
// Stream variant (kind kGptStream, ALiBi, banded causal mask of width block_size): a rolling KV cache of the last
// block_size tokens per layer; ALiBi depends only on the distance between tokens, so one incremental step is exact
// for any sequence length.
// A step that fails (prediction_error.hpp: a refused input, a non-finite prediction or cache entry) changes nothing:
// each step computes into cache columns and a staged window that no committed step reads, and commits (advances
// tokensSeen(), swaps the staged window in) only once everything it keeps is finite.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "kt_inverse/prediction_error.hpp"
#include "kt_inverse/weights_file.hpp"

namespace kt_inverse {

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using TokenVector = Eigen::Matrix<float, 14, 1>;

/// The raw token [r (3), T (4), r_d (3), T_d (4) = 0] of one step (m, N).
TokenVector makeToken(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d);

class GptRuntime {
 public:
  /// Checks the tensors against the configuration (validateTensors) and the token layout (token_dim 14,
  /// output_dim 4); throws std::runtime_error "<source>: ..." otherwise.
  explicit GptRuntime(const WeightsFile& w, const std::string& source = "<weights>");
  /// readWeights(path) then the constructor.
  static GptRuntime load(const std::string& path);

  const GptConfig& config() const { return cfg_; }
  ModelKind kind() const { return gptKind(cfg_); }

  /// Forget the history (a new sequence starts at position 0).
  void reset();
  /// Append the token of this step, [r, T, r_d, masked T_d], and return the predicted T_d (N, de-normalised).
  /// Throws std::invalid_argument for an input normalizeToken refuses and NonFinitePrediction for a non-finite
  /// prediction or cache entry; the history is then as before the call.
  Eigen::Vector4d step(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d);
  /// The same with a raw token (its T_d entries are ignored: masked).
  Eigen::Vector4d stepToken(const TokenVector& raw);
  /// Tokens given since the last reset().
  long tokensSeen() const { return seen_; }

  /// Reference full recompute (allocates; for tests): raw tokens as columns [14 x n] (T_d rows ignored) -> the
  /// de-normalised outputs [4 x n] of every position, with the causal mask (banded to block_size for the stream
  /// variant). Window variant: the first column is position 0 and n <= block_size (throws std::invalid_argument
  /// otherwise); stream variant: any n.
  Eigen::MatrixXf forwardWindow(const Eigen::MatrixXf& tokens) const;

  /// The normalised model input of a raw token: first 10 features (x - mean) / std, the 4 masked ones exactly 0.
  /// Throws std::invalid_argument naming the feature when one is not finite or exceeds kMaxNormalizedInput.
  TokenVector normalizeToken(const TokenVector& raw) const;

 private:
  struct Layer {
    Eigen::VectorXf ln1_w, ln1_b, ln2_w, ln2_b;
    Eigen::MatrixXf qkv_w, proj_w, fc_w, fc2_w;  // [out, in], stored column-major (for the window GEMMs)
    Eigen::VectorXf qkv_b, proj_b, fc_b, fc2_b;
  };

  void stepIncremental(int slot, int keys);
  void recomputeWindow(const Eigen::MatrixXf& window);
  void requireFinite(const Eigen::Vector4d& out, int cacheSlot) const;
  void linear(const Eigen::MatrixXf& W, const Eigen::VectorXf& b, const Eigen::MatrixXf& in, Eigen::MatrixXf& out,
              bool accumulate);
  template <class SlotOf>
  void attend(const float* q, const Eigen::MatrixXf& K, const Eigen::MatrixXf& V, int kOffset, int vOffset, int keys,
              SlotOf slotOf, float* out);
  void finish(const float* x, Eigen::Vector4d& out);
  // Attention of one query (the first d values at q) over `keys` keys; key k (distance k from the query) is
  // rows kOffset.. / vOffset.. of column slotOf(k) of K / V. Writes d values to out.
  template <int HD, class SlotOf>
  void attendOne(const float* q, const Eigen::MatrixXf& K, const Eigen::MatrixXf& V, int kOffset, int vOffset, int keys,
                 SlotOf slotOf, float* out);

  GptConfig cfg_;
  int d_ = 0, hd_ = 0;
  float scale_ = 1.0f;
  RowMatrixXf tok_w_;
  Eigen::VectorXf tok_b_;
  Eigen::MatrixXf pos_;  // [d, block_size], column p = position p (kLearned only)
  std::vector<Layer> layers_;
  Eigen::VectorXf lnf_w_, lnf_b_, head_b_;
  RowMatrixXf head_w_;
  Eigen::VectorXf in_mean_, in_inv_std_, out_mean_, out_std_;
  std::vector<float> slopes_;  // ALiBi (stream) or zeros (window)

  // State and preallocated work buffers.
  long seen_ = 0;
  Eigen::MatrixXf tokens_;          // [14, block_size] normalised window (window variant)
  Eigen::MatrixXf staged_;          // [14, block_size] the sliding window with the new token, until it commits
  std::vector<Eigen::MatrixXf> K_;  // per layer [d, block_size]: KV cache (window: by position; stream: ring)
  std::vector<Eigen::MatrixXf> V_;
  Eigen::VectorXf x_, h_, qkv_, a_, m_, y_;  // one token
  Eigen::MatrixXf X_, H_, QKV_, A_, M_;      // whole window
  Eigen::VectorXf scores_;
};

}  // namespace kt_inverse
