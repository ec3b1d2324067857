// The training loss of kt_train (libtorch; only the trainer and its tests include this header).
#pragma once

#include <torch/torch.h>

namespace kt_inverse {
namespace trainer {

// Loss (7) on normalised tensions [..., 4] (T1..T4; pairs (T1, T3) and (T2, T4)), averaged over every position.
// With both weights 1 it is torch::mse_loss(prediction, target) itself. Otherwise the residual e = prediction -
// target is taken in the orthonormal basis (e1 - e3)/sqrt2, (e2 - e4)/sqrt2 (the pair differences, which set the
// tip) and (e1 + e3)/sqrt2, (e2 + e4)/sqrt2 (the common modes, which the tip barely shows), and the squares of the
// first two are weighted by pair_weight, of the last two by common_weight:
//   loss = mean over positions of [pair_weight ((e1 - e3)^2 + (e2 - e4)^2) + common_weight ((e1 + e3)^2 +
//          (e2 + e4)^2)] / 8,
// which for weights 1 is the same mean of e_i^2 (the basis is a rotation), to rounding.
torch::Tensor tensionLoss(const torch::Tensor& prediction, const torch::Tensor& target, double pair_weight,
                          double common_weight);

}  // namespace trainer
}  // namespace kt_inverse
