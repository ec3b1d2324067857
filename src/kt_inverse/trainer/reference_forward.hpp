// libtorch's forward of a weights file, for tests comparing the Eigen runtime with the trainer (no torch types).
#pragma once

#include <vector>

#include "kt_inverse/weights_file.hpp"

namespace kt_inverse {
namespace trainer {

// GPT: raw tokens [T, 14] row-major (one sequence) -> de-normalised T_d [T, 4] (N).
// FFNN: raw inputs [T, 3] -> [T, 4]. Computed by the trainer's libtorch model (float32, one thread as set).
std::vector<float> torchForward(const WeightsFile& w, const std::vector<float>& raw_inputs, int rows);

}  // namespace trainer
}  // namespace kt_inverse
