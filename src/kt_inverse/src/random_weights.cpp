#include "kt_inverse/random_weights.hpp"

#include <cmath>
#include <random>

namespace kt_inverse {

WeightsFile randomWeights(ModelKind kind, const GptConfig& gpt, const FfnnConfig& ffnn, uint32_t seed) {
  WeightsFile w;
  w.kind = kind;
  w.gpt = gpt;
  w.gpt.positions = kind == ModelKind::kGptStream ? GptConfig::Positions::kAlibi : GptConfig::Positions::kLearned;
  w.ffnn = ffnn;
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::uniform_real_distribution<float> uniform(0.5f, 2.0f);
  auto ends = [](const std::string& s, const std::string& e) {
    return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
  };
  for (const TensorSpec& s : expectedTensors(w)) {
    NamedTensor t{s.name, s.shape, {}};
    std::size_t n = 1;
    for (uint32_t d : s.shape) n *= d;
    t.data.resize(n);
    const bool layerNorm = s.name.find("ln") != std::string::npos;
    for (float& v : t.data) {
      if (ends(s.name, "_std"))
        v = uniform(rng);
      else if (ends(s.name, "_mean"))
        v = 0.1f * normal(rng);
      else if (layerNorm && ends(s.name, ".weight"))
        v = 1.0f + 0.1f * normal(rng);
      else if (ends(s.name, ".weight"))
        v = normal(rng) / std::sqrt(static_cast<float>(s.shape[1]));
      else
        v = 0.02f * normal(rng);  // biases, pos_emb
    }
    w.tensors.push_back(std::move(t));
  }
  return w;
}

}  // namespace kt_inverse
