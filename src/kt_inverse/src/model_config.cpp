#include "kt_inverse/model_config.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace kt_inverse {

double alibiSlope(int head, int n_head) { return std::pow(2.0, -8.0 * (head + 1) / n_head); }

namespace {
void requireInRange(int v, int max, const char* what) {
  if (v < 1 || v > max)
    throw std::invalid_argument(std::string(what) + " must be in [1, " + std::to_string(max) + "], got " +
                                std::to_string(v));
}
}  // namespace

void validateConfig(const GptConfig& c) {
  requireInRange(c.block_size, ConfigLimits::kBlockSize, "block_size");
  requireInRange(c.n_layer, ConfigLimits::kLayers, "n_layer");
  requireInRange(c.n_head, ConfigLimits::kHeads, "n_head");
  requireInRange(c.n_embd, ConfigLimits::kEmbedding, "n_embd");
  requireInRange(c.token_dim, ConfigLimits::kInputDim, "token_dim");
  requireInRange(c.output_dim, ConfigLimits::kOutputDim, "output_dim");
  if (c.n_embd % c.n_head != 0)
    throw std::invalid_argument("n_embd (" + std::to_string(c.n_embd) + ") must be divisible by n_head (" +
                                std::to_string(c.n_head) + ")");
  if (c.token_dim <= c.output_dim)
    throw std::invalid_argument("token_dim (" + std::to_string(c.token_dim) + ") must exceed output_dim (" +
                                std::to_string(c.output_dim) + ")");
}

void validateConfig(const FfnnConfig& c) {
  requireInRange(c.input_dim, ConfigLimits::kInputDim, "input_dim");
  requireInRange(c.hidden, ConfigLimits::kHidden, "hidden");
  requireInRange(c.hidden_layers, ConfigLimits::kLayers, "hidden_layers");
  requireInRange(c.output_dim, ConfigLimits::kOutputDim, "output_dim");
}

}  // namespace kt_inverse
