// kt_train's models in libtorch (only the trainer includes this header: torch/torch.h is slow to compile).
// The architecture is exactly model_config.hpp's; the trainable tensors are held by their weights-file names
// (expectedGptTensors / expectedFfnnTensors without the norm.* entries), so the export is 1:1 by name.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "kt_inverse/model_config.hpp"
#include "kt_inverse/weights_file.hpp"

namespace kt_inverse {
namespace trainer {

struct TorchModel {
  ModelKind kind = ModelKind::kGptWindow;
  GptConfig gpt;
  FfnnConfig ffnn;
  std::vector<std::string> names;               // trainable tensors, in file order
  std::map<std::string, torch::Tensor> params;  // float32, requires_grad
  // Normalisation (train-set statistics), float32 1-D.
  torch::Tensor input_mean, input_std, output_mean, output_std;

  // Fresh model, minGPT-style initialisation from the current torch seed; statistics mean 0 / std 1.
  static TorchModel create(ModelKind kind, const GptConfig& gpt, const FfnnConfig& ffnn);
  static TorchModel fromWeights(const WeightsFile& w);  // validates the tensors first
  WeightsFile toWeights() const;                        // validated; norm.* from the statistics

  std::vector<torch::Tensor> parameters() const;
  std::vector<torch::Tensor> decayParameters() const;    // Linear weights (2-D, not pos_emb)
  std::vector<torch::Tensor> noDecayParameters() const;  // biases, LayerNorms, pos_emb
  int64_t parameterCount() const;

  // Raw inputs -> normalised inputs: GPT tokens [.., 14] (the 4 masked features stay 0), FFNN inputs [.., 3].
  torch::Tensor normaliseInputs(const torch::Tensor& raw) const;
  torch::Tensor normaliseTargets(const torch::Tensor& raw) const;
  torch::Tensor denormaliseOutputs(const torch::Tensor& y) const;
  // Normalised in -> normalised out. GPT: [B, T, 14] -> [B, T, 4]; FFNN: [B, 3] -> [B, 4].
  torch::Tensor forward(const torch::Tensor& x) const;
};

}  // namespace trainer
}  // namespace kt_inverse
