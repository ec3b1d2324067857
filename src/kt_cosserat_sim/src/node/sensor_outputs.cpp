#include "kt_cosserat_sim/sensor_outputs.hpp"

#include <cmath>
#include <sstream>

namespace kt_cosserat_sim {
namespace limb_sim {
namespace {

constexpr double kMaxDelay = 10.0;       // s
constexpr int kMaxDelaySamples = 10000;  // queued messages of the delay line

bool positiveFinite(double value) { return std::isfinite(value) && value > 0.0; }

}  // namespace

int MocapOptions::delaySamples() const { return static_cast<int>(std::lround(delay * rate)); }

std::optional<std::string> validate(const MocapOptions& o) {
  std::ostringstream out;
  if (!positiveFinite(o.rate)) {
    out << "mocap/rate = " << o.rate << " Hz must be positive and finite";
  } else if (!std::isfinite(o.noise_std) || o.noise_std < 0.0) {
    out << "mocap/noise_std = " << o.noise_std << " m must be non-negative and finite";
  } else if (!std::isfinite(o.delay) || o.delay < 0.0 || o.delay > kMaxDelay) {
    out << "mocap/delay = " << o.delay << " s must be in [0, " << kMaxDelay << "]";
  } else if (o.delaySamples() > kMaxDelaySamples) {
    out << "mocap/delay = " << o.delay << " s is " << o.delaySamples() << " samples at mocap/rate = " << o.rate
        << " Hz; at most " << kMaxDelaySamples << " can be queued";
  } else if (!o.marker_offset.allFinite() || o.marker_offset.norm() > 1.0) {
    out << "mocap/marker_offset must be finite and within 1 m of the tip";
  } else {
    return std::nullopt;
  }
  return out.str();
}

std::optional<std::string> validate(const TendonStateOptions& o) {
  if (positiveFinite(o.rate)) return std::nullopt;
  std::ostringstream out;
  out << "tendon_states/rate = " << o.rate << " Hz must be positive and finite";
  return out.str();
}

MocapSampler::MocapSampler(const MocapOptions& options, const Eigen::Isometry3d& frame_T_base)
    : frame_T_base_(frame_T_base),
      marker_offset_(options.marker_offset),
      noise_std_(options.noise_std),
      rng_(static_cast<std::mt19937_64::result_type>(options.seed)) {}

Eigen::Isometry3d MocapSampler::sample(const Eigen::Isometry3d& base_T_tip) {
  Eigen::Isometry3d frame_T_marker = frame_T_base_ * base_T_tip * Eigen::Translation3d(marker_offset_);
  // std::normal_distribution needs a positive standard deviation: a noise-free sampler draws nothing.
  if (noise_std_ > 0.0) {
    for (int axis = 0; axis < 3; ++axis) frame_T_marker.translation()(axis) += noise_std_ * normal_(rng_);
  }
  return frame_T_marker;
}

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
