// Seeded random weights of any configuration, in the weights-file layout (expectedTensors), for tests and
// benchmarks: Linear weights N(0, 1/in), biases N(0, 0.02^2), LayerNorm gains 1 + N(0, 0.1^2), positional
// embedding N(0, 0.02^2), normalisation means N(0, 0.1^2) and stds in [0.5, 2]. Deterministic for a seed (with
// the same standard library).
#pragma once

#include <cstdint>

#include "kt_inverse/weights_file.hpp"

namespace kt_inverse {

/// A complete WeightsFile of this kind (gpt used for the GPT kinds, its positions set from the kind; ffnn for kFfnn).
WeightsFile randomWeights(ModelKind kind, const GptConfig& gpt, const FfnnConfig& ffnn, uint32_t seed);

}  // namespace kt_inverse
