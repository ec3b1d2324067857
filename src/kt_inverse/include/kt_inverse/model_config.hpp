// Model configurations of kt_inverse: the Kinematics Transformer (a minGPT-style decoder, paper section IV) and the
// FFNN baseline. ROS-free, no libtorch: shared by the Eigen runtime and the libtorch trainer (kt_train), which must
// build exactly the architecture documented here so that its state_dict maps 1:1 onto the weights file.
//
// Token (one per step n), token_dim = 14:
//   tau(n) = [ r(n) (3) | T(n) (4) | r_d(n) (3) | T_d(n) (4) ]
//   r: current tip position (m), T: current tendon tensions (N), r_d: desired tip position (m), T_d: desired tensions,
//   always masked with zeros in the input (the model predicts them).
// Normalisation (stored with the model, training-set statistics): the first 10 (unmasked) features are normalised
//   x' = (x - input_mean) / input_std; the 4 masked features stay exactly 0 after normalisation. The head's output y
//   is de-normalised T_d = y * output_std + output_mean (N).
//
// GPT (torch module names in brackets; Linear weights are [out, in] as torch.nn.Linear):
//   x = tok_emb(token')                    [tok_emb]  Linear(token_dim, n_embd, bias)
//   x += pos_emb[position]                 [pos_emb]  learned [block_size, n_embd]   (kLearned only)
//   for each of n_layer blocks (pre-LayerNorm):
//     x += attn(ln1(x))                    [blocks.i.ln1] LayerNorm(n_embd, eps 1e-5)
//                                          [blocks.i.attn.qkv] Linear(n_embd, 3 n_embd, bias), rows split q | k | v,
//                                            head h owns the contiguous rows h*hd .. h*hd+hd-1 of each (hd = n_embd /
//                                            n_head); scores q.k / sqrt(hd), causal softmax, heads concatenated
//                                          [blocks.i.attn.proj] Linear(n_embd, n_embd, bias)
//     x += mlp(ln2(x))                     [blocks.i.ln2] LayerNorm; [blocks.i.mlp.fc] Linear(n_embd, 4 n_embd),
//                                            exact GELU 0.5 x (1 + erf(x / sqrt 2)) (torch's default),
//                                          [blocks.i.mlp.proj] Linear(4 n_embd, n_embd)
//   x = ln_f(x)                            [ln_f] LayerNorm
//   y = head(x)                            [head] Linear(n_embd, output_dim, bias)  -> normalised T_d
// No dropout at inference.
//
// Positions:
//   kLearned ("window", the paper's model): learned absolute positional embedding pos_emb [block_size, n_embd]; the
//     model sees at most block_size tokens, the first token of the window at position 0; plain causal mask.
//   kAlibi ("KT-stream"): no positional embedding; ALiBi: head h adds -m_h * (i - j) to the score of query i on key j,
//     m_h = 2^(-8 (h + 1) / n_head) (h = 0 .. n_head-1); the causal mask is banded: query i sees keys
//     j in [i - block_size + 1, i]. A rolling KV cache of block_size tokens is then exact for any sequence length.
//
// FFNN baseline: r_d (3, normalised) -> [Linear(in, hidden), ReLU] x hidden_layers -> Linear(hidden, output_dim) ->
//   de-normalised T (N). Torch names fc.0, fc.1, ..., fc.<hidden_layers> (weight [out, in], bias [out]).
#pragma once

#include <cstdint>

namespace kt_inverse {

/// What a weights file holds (its `kind` field).
enum class ModelKind : uint32_t { kGptWindow = 0, kGptStream = 1, kFfnn = 2 };

struct GptConfig {
  int block_size = 25;  ///< window (kLearned) / attention band (kAlibi) in tokens
  int n_layer = 12;
  int n_head = 8;
  int n_embd = 128;  ///< d; must be divisible by n_head
  int token_dim = 14;
  int output_dim = 4;
  enum class Positions { kLearned, kAlibi } positions = Positions::kLearned;
};

struct FfnnConfig {
  int input_dim = 3;
  int hidden = 256;
  int hidden_layers = 2;
  int output_dim = 4;
};

/// Number of unmasked (normalised) token features: token_dim - output_dim (= 10: r, T, r_d).
inline int unmaskedFeatures(const GptConfig& c) { return c.token_dim - c.output_dim; }

/// The kind that goes with a GPT configuration's positions.
inline ModelKind gptKind(const GptConfig& c) {
  return c.positions == GptConfig::Positions::kLearned ? ModelKind::kGptWindow : ModelKind::kGptStream;
}

/// ALiBi slope of head h: 2^(-8 (h + 1) / n_head).
double alibiSlope(int head, int n_head);

/// Inclusive upper limits of the configuration fields (the lower limit of each is 1). A weights file's
/// configuration decides how many tensors the loader expects and how large the runtimes' caches and work buffers
/// are, so every field is bounded before anything is sized from it; the limits are far above the paper's models
/// (GPT 25 / 12 / 8 / 128, FFNN 256 x 2) and documented in docs/kt_weights_format.md.
struct ConfigLimits {
  static constexpr int kBlockSize = 1024;
  static constexpr int kLayers = 64;  ///< n_layer and FFNN hidden_layers
  static constexpr int kHeads = 64;
  static constexpr int kEmbedding = 2048;  ///< n_embd
  static constexpr int kHidden = 8192;     ///< FFNN hidden width
  static constexpr int kInputDim = 64;     ///< GPT token_dim and FFNN input_dim
  static constexpr int kOutputDim = 16;
};

/// Throws std::invalid_argument naming the bad field and its limits (a size outside [1, ConfigLimits],
/// n_embd % n_head != 0, token_dim <= output_dim).
void validateConfig(const GptConfig& c);
void validateConfig(const FfnnConfig& c);

}  // namespace kt_inverse
