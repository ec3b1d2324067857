#include "kt_inverse/tension_predictor.hpp"

#include <cstdlib>
#include <stdexcept>

#include "kt_inverse/ffnn_runtime.hpp"
#include "kt_inverse/gpt_runtime.hpp"

namespace kt_inverse {
namespace {

void requireFinite(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) {
  if (!r.allFinite()) throw std::invalid_argument("current tip position is not finite");
  if (!T.allFinite()) throw std::invalid_argument("current tensions are not finite");
  if (!r_d.allFinite()) throw std::invalid_argument("desired tip position is not finite");
}

class GptPredictor final : public TensionPredictor {
 public:
  GptPredictor(const WeightsFile& w, const std::string& source) : runtime_(w, source) {}
  ModelKind kind() const override { return runtime_.kind(); }
  void reset() override { runtime_.reset(); }
  Eigen::Vector4d predict(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) override {
    requireFinite(r, T, r_d);
    return runtime_.step(r, T, r_d);
  }

 private:
  GptRuntime runtime_;
};

class FfnnPredictor final : public TensionPredictor {
 public:
  FfnnPredictor(const WeightsFile& w, const std::string& source) : runtime_(w, source) {}
  ModelKind kind() const override { return ModelKind::kFfnn; }
  void reset() override {}
  Eigen::Vector4d predict(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) override {
    requireFinite(r, T, r_d);
    return runtime_.predict(r_d);
  }

 private:
  FfnnRuntime runtime_;
};

}  // namespace

std::unique_ptr<TensionPredictor> makePredictor(const WeightsFile& w, const std::string& source,
                                                std::optional<ModelKind> expected) {
  if (expected && w.kind != *expected)
    throw std::runtime_error(source + ": holds a " + variantName(w.kind) + " model, not the " + variantName(*expected) +
                             " model asked for");
  if (w.kind == ModelKind::kFfnn) return std::make_unique<FfnnPredictor>(w, source);
  return std::make_unique<GptPredictor>(w, source);
}

std::unique_ptr<TensionPredictor> loadPredictor(const std::string& path, std::optional<ModelKind> expected) {
  return makePredictor(readWeights(path), path, expected);
}

std::string variantName(ModelKind kind) {
  switch (kind) {
    case ModelKind::kGptWindow: return "window";
    case ModelKind::kGptStream: return "stream";
    case ModelKind::kFfnn: return "ffnn";
  }
  return "unknown";
}

std::optional<ModelKind> parseVariant(const std::string& name) {
  for (ModelKind k : {ModelKind::kGptWindow, ModelKind::kGptStream, ModelKind::kFfnn})
    if (name == variantName(k)) return k;
  return std::nullopt;
}

std::string shippedModelPath(ModelKind kind) {
  const char* env = std::getenv("KT_INVERSE_MODEL_DIR");
  const std::string dir = env && *env ? env : KT_INVERSE_MODEL_DIR;
  const std::string file = kind == ModelKind::kFfnn ? "ffnn.ktw" : "kt_" + variantName(kind) + ".ktw";
  return dir + "/" + file;
}

Eigen::Vector4d clampTensions(const Eigen::Vector4d& T, double max_tension) {
  return T.cwiseMax(0.0).cwiseMin(max_tension);
}

}  // namespace kt_inverse
