#include "kt_inverse/tension_predictor.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "kt_inverse/ffnn_runtime.hpp"
#include "kt_inverse/gpt_runtime.hpp"

namespace kt_inverse {
namespace {

const std::string kModelSuffix = ".ktw";

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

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

namespace {

// An install space has the models at <prefix>/share/kt_inverse/models beside the <prefix>/lib/ this library was loaded
// from, wherever the prefix was moved (DESTDIR, a copied folder); a devel space has no such folder and uses the
// source tree's models/ (KT_INVERSE_MODEL_DIR, set at compile time).
std::string packageModelDir() {
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&packageModelDir), &info) != 0 && info.dli_fname != nullptr) {
    const std::filesystem::path installed =
        std::filesystem::path(info.dli_fname).parent_path().parent_path() / "share" / "kt_inverse" / "models";
    std::error_code error;
    if (std::filesystem::is_directory(installed, error)) return installed.string();
  }
  return KT_INVERSE_MODEL_DIR;
}

}  // namespace

std::string shippedModelDir() {
  const char* env = std::getenv("KT_INVERSE_MODEL_DIR");
  return env && *env ? env : packageModelDir();
}

std::string shippedModelPath(ModelKind kind) {
  const std::string name = kind == ModelKind::kFfnn ? "ffnn" : "kt_" + variantName(kind);
  return shippedModelDir() + "/" + name + kModelSuffix;
}

std::vector<std::string> shippedModelNames() {
  std::vector<std::string> names;
  std::error_code error;
  for (std::filesystem::directory_iterator it(shippedModelDir(), error), end; !error && it != end;
       it.increment(error)) {
    const std::string file = it->path().filename().string();
    if (endsWith(file, kModelSuffix) && file.size() > kModelSuffix.size() && it->is_regular_file(error))
      names.push_back(file.substr(0, file.size() - kModelSuffix.size()));
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string resolveModelPath(const std::string& name_or_file) {
  if (name_or_file.empty()) throw std::invalid_argument("empty model name or file");
  if (name_or_file.find('/') != std::string::npos || endsWith(name_or_file, kModelSuffix)) return name_or_file;
  const std::string path = shippedModelDir() + "/" + name_or_file + kModelSuffix;
  std::error_code error;
  if (std::filesystem::is_regular_file(path, error)) return path;
  const std::vector<std::string> names = shippedModelNames();
  std::string message = "model '" + name_or_file + "' is not a shipped model's name (no " + path + "); the models in " +
                        shippedModelDir() + " are: ";
  for (std::size_t i = 0; i < names.size(); ++i) message += (i ? ", " : "") + names[i];
  if (names.empty()) message += "none";
  throw std::invalid_argument(message + " (a file path has a '/' or ends in " + kModelSuffix + ")");
}

Eigen::Vector4d clampTensions(const Eigen::Vector4d& T, double max_tension) {
  return T.cwiseMax(0.0).cwiseMin(max_tension);
}

}  // namespace kt_inverse
