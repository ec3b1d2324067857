#include "kt_inverse/ffnn_runtime.hpp"

#include <stdexcept>

#include "nn_kernels.hpp"

namespace kt_inverse {

FfnnRuntime::FfnnRuntime(const WeightsFile& w, const std::string& source) {
  validateFfnnTensors(w, source);
  cfg_ = w.ffnn;
  if (cfg_.input_dim != 3 || cfg_.output_dim != 4)
    throw std::runtime_error(source + ": the runtime needs input_dim 3 and output_dim 4, the file has " +
                             std::to_string(cfg_.input_dim) + " and " + std::to_string(cfg_.output_dim));
  for (int k = 0; k <= cfg_.hidden_layers; ++k) {
    const std::string b = "fc." + std::to_string(k) + ".";
    w_.push_back(detail::mapMatrix(w, b + "weight"));
    b_.push_back(detail::copyVector(w, b + "bias"));
  }
  in_mean_ = detail::copyVector(w, "norm.input_mean");
  in_inv_std_ = detail::copyVector(w, "norm.input_std").cwiseInverse();
  out_mean_ = detail::copyVector(w, "norm.output_mean");
  out_std_ = detail::copyVector(w, "norm.output_std");
  x_.setZero(3);
  h0_.setZero(cfg_.hidden);
  h1_.setZero(cfg_.hidden);
  y_.setZero(cfg_.output_dim);
}

FfnnRuntime FfnnRuntime::load(const std::string& path) { return FfnnRuntime(readWeights(path), path); }

Eigen::Vector4d FfnnRuntime::predict(const Eigen::Vector3d& r_d) {
  static const char* const kFeatures[3] = {"r_d.x", "r_d.y", "r_d.z"};
  const Eigen::Vector3f raw = r_d.cast<float>();
  // Element by element: Eigen's packet path over a fixed 3-vector and a dynamic one reads 4 floats (-Warray-bounds).
  for (int i = 0; i < 3; ++i) x_[i] = (raw[i] - in_mean_[i]) * in_inv_std_[i];
  detail::requireModelInput(x_.data(), raw.data(), kFeatures, 3);
  detail::gemv(w_[0], b_[0], x_.data(), h0_.data(), false);
  h0_ = h0_.cwiseMax(0.0f);
  for (int k = 1; k < cfg_.hidden_layers; ++k) {
    detail::gemv(w_[k], b_[k], h0_.data(), h1_.data(), false);
    h0_ = h1_.cwiseMax(0.0f);
  }
  detail::gemv(w_.back(), b_.back(), h0_.data(), y_.data(), false);
  const Eigen::Vector4d T = (y_.cwiseProduct(out_std_) + out_mean_).cast<double>();
  if (!T.allFinite()) throw NonFinitePrediction("the FFNN produced a non-finite prediction");
  return T;
}

}  // namespace kt_inverse
