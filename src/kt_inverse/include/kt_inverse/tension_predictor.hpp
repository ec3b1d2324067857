// One interface over the three inverse models (paper section IV): given the current state s(n) = [r(n), T(n)] and
// the desired tip r_d(n), predict the tensions T_d(n) that reach it. The window and stream transformers keep the
// history of the sequence (reset() starts a new one, from the rest state); the FFNN uses r_d only.
// What the tools, the evaluation and the ROS node share; Eigen only, no ROS, no libtorch.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kt_inverse/prediction_error.hpp"
#include "kt_inverse/weights_file.hpp"

namespace kt_inverse {

class TensionPredictor {
 public:
  virtual ~TensionPredictor() = default;
  virtual ModelKind kind() const = 0;
  /// Forget the history: the next predict() is the first step of a new sequence.
  virtual void reset() = 0;
  /// T_d (N) for the current tip r (m, limb_base), the current tensions T (N) and the desired tip r_d (m).
  /// Not clamped: the caller applies its tension limits (clampTensions). Never returns a non-finite T_d; instead
  /// it throws (prediction_error.hpp), and the history and KV cache are then exactly as before the call, so the
  /// next predict() gives what it would have given had the failed one never been made:
  ///   std::invalid_argument  an input refused before the model: not finite, or beyond the model's range
  ///                          (a normalised feature above kMaxNormalizedInput, e.g. a goal 1e38 m away);
  ///   NonFinitePrediction    the model produced a non-finite value from an accepted input (a model failure).
  /// The message says which. No heap allocation when it succeeds.
  virtual Eigen::Vector4d predict(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) = 0;
};

/// The predictor of a weights file of any kind (the runtimes validate it; std::runtime_error "<source>: ...").
/// With `expected` set, a file of another kind is refused with a message naming the file, its kind and the
/// expected one.
std::unique_ptr<TensionPredictor> makePredictor(const WeightsFile& w, const std::string& source,
                                                std::optional<ModelKind> expected = std::nullopt);
/// readWeights(path) then makePredictor.
std::unique_ptr<TensionPredictor> loadPredictor(const std::string& path,
                                                std::optional<ModelKind> expected = std::nullopt);

/// "window", "stream", "ffnn" (the --variant names of the tools and the node's `variant` parameter).
std::string variantName(ModelKind kind);
std::optional<ModelKind> parseVariant(const std::string& name);

/// The variant the tools and the node use when none is given: the more accurate of the two transformers in our
/// evaluation (README, "Tables II-III").
constexpr ModelKind kDefaultVariant = ModelKind::kGptStream;

/// The folder of the shipped models: $KT_INVERSE_MODEL_DIR when set, otherwise the installed share/kt_inverse/models
/// beside the lib/ folder of this library (an install space), otherwise the package's source models/ directory.
std::string shippedModelDir();

/// The paper's trained model of a variant, shipped with the package: <model dir>/kt_window.ktw, kt_stream.ktw,
/// ffnn.ktw (the names kt_window, kt_stream, ffnn).
std::string shippedModelPath(ModelKind kind);

/// The names of the shipped models: every <NAME>.ktw of shippedModelDir(), sorted (models/README.md lists them).
/// Empty when the folder cannot be read.
std::vector<std::string> shippedModelNames();

/// What the tools' --model and the node's model_file take: a file path or a shipped model's name. A value with a
/// '/' or ending in ".ktw" is a path and comes back as it is (a file of another name in the current directory:
/// ./NAME); any other value is a name, <model dir>/<NAME>.ktw. Throws std::invalid_argument for an empty value or
/// an unknown name, the message listing the names there are. The model's variant is the file's, not the name's.
std::string resolveModelPath(const std::string& name_or_file);

/// Each tension clamped into [0, max_tension] (N): tendons only pull, and the actuators have a limit.
Eigen::Vector4d clampTensions(const Eigen::Vector4d& T, double max_tension);

}  // namespace kt_inverse
