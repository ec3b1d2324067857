// What the runtimes (GptRuntime::step, FfnnRuntime::predict, TensionPredictor::predict) throw when a step cannot
// give a usable prediction. Either way the runtime is exactly as before the call (history, KV cache,
// tokensSeen()): the next step gives what it would have given had the failed call never been made.
//   std::invalid_argument  the input is refused before it reaches the model: a non-finite feature, or one whose
//                          normalised value exceeds kMaxNormalizedInput (a finite goal of 1e38 m would overflow
//                          float in the normalisation and poison the history).
//   NonFinitePrediction    the model itself produced a non-finite value (the prediction, or a key/value that would
//                          enter the KV cache) from an accepted input: the step is rolled back.
#pragma once

#include <stdexcept>

namespace kt_inverse {

/// Largest magnitude of a normalised model input, (x - mean) / std, that the runtimes accept: a million training
/// standard deviations (about 0.13 m and 2.9 N for the shipped models, so 130 km and 2.9 MN), far outside any state
/// of the limb, while the token, its embedding and the LayerNorm variances stay many orders of magnitude inside
/// float range.
constexpr float kMaxNormalizedInput = 1e6f;

class NonFinitePrediction : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace kt_inverse
