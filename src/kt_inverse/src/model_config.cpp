#include "kt_inverse/model_config.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace kt_inverse {

double alibiSlope(int head, int n_head) { return std::pow(2.0, -8.0 * (head + 1) / n_head); }

namespace {
void requirePositive(int v, const char* what) {
  if (v <= 0) throw std::invalid_argument(std::string(what) + " must be positive, got " + std::to_string(v));
}
}  // namespace

void validateConfig(const GptConfig& c) {
  requirePositive(c.block_size, "block_size");
  requirePositive(c.n_layer, "n_layer");
  requirePositive(c.n_head, "n_head");
  requirePositive(c.n_embd, "n_embd");
  requirePositive(c.token_dim, "token_dim");
  requirePositive(c.output_dim, "output_dim");
  if (c.n_embd % c.n_head != 0)
    throw std::invalid_argument("n_embd (" + std::to_string(c.n_embd) + ") must be divisible by n_head (" +
                                std::to_string(c.n_head) + ")");
  if (c.token_dim <= c.output_dim)
    throw std::invalid_argument("token_dim (" + std::to_string(c.token_dim) + ") must exceed output_dim (" +
                                std::to_string(c.output_dim) + ")");
}

void validateConfig(const FfnnConfig& c) {
  requirePositive(c.input_dim, "input_dim");
  requirePositive(c.hidden, "hidden");
  requirePositive(c.hidden_layers, "hidden_layers");
  requirePositive(c.output_dim, "output_dim");
}

}  // namespace kt_inverse
