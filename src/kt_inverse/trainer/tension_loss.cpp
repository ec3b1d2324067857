#include "tension_loss.hpp"

namespace kt_inverse {
namespace trainer {

torch::Tensor tensionLoss(const torch::Tensor& prediction, const torch::Tensor& target, double pair_weight,
                          double common_weight) {
  // The default stays the very computation of before (the same losses and weights, bit for bit).
  if (pair_weight == 1.0 && common_weight == 1.0) return torch::mse_loss(prediction, target);
  const torch::Tensor e = prediction - target;
  const torch::Tensor e1 = e.select(-1, 0), e2 = e.select(-1, 1), e3 = e.select(-1, 2), e4 = e.select(-1, 3);
  const torch::Tensor pair = (e1 - e3).square() + (e2 - e4).square();
  const torch::Tensor common = (e1 + e3).square() + (e2 + e4).square();
  return (pair_weight * pair + common_weight * common).mean() / 8.0;
}

}  // namespace trainer
}  // namespace kt_inverse
