// Eigen inference of the FFNN baseline (model_config.hpp): desired tip position -> tendon tensions, each step
// independent. Float storage and compute, no allocation in a successful predict().
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "kt_inverse/gpt_runtime.hpp"  // RowMatrixXf
#include "kt_inverse/prediction_error.hpp"
#include "kt_inverse/weights_file.hpp"

namespace kt_inverse {

class FfnnRuntime {
 public:
  /// Checks the tensors (validateFfnnTensors) and output_dim 4, input_dim 3; throws std::runtime_error
  /// "<source>: ..." otherwise.
  explicit FfnnRuntime(const WeightsFile& w, const std::string& source = "<weights>");
  static FfnnRuntime load(const std::string& path);

  const FfnnConfig& config() const { return cfg_; }
  /// T (N, de-normalised) for the desired tip r_d (m). Throws std::invalid_argument for an r_d the normalisation
  /// refuses, NonFinitePrediction for a non-finite T (prediction_error.hpp); the FFNN keeps no history.
  Eigen::Vector4d predict(const Eigen::Vector3d& r_d);

 private:
  FfnnConfig cfg_;
  std::vector<Eigen::MatrixXf> w_;  // [out, in], column-major
  std::vector<Eigen::VectorXf> b_;
  Eigen::VectorXf in_mean_, in_inv_std_, out_mean_, out_std_;
  Eigen::VectorXf x_, h0_, h1_, y_;
};

}  // namespace kt_inverse
