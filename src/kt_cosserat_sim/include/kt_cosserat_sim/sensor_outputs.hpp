// The simulated limb as a real limb's sensors would report it (kt_bringup/docs/real_limb.md): a motion-capture
// system that tracks a marker on the tip disc, with Gaussian noise and a latency, and load cells on the tendons.
// limb_sim_node publishes them on kt/mocap/tip and kt/tendon_states so that the real-limb path (limb_state_assembler
// -> kt_inverse_node) runs against the simulator. ROS-free: options, the sampler and the delay line.
#pragma once

#include <Eigen/Geometry>

#include <cstddef>
#include <deque>
#include <optional>
#include <random>
#include <string>

namespace kt_cosserat_sim {
namespace limb_sim {

struct MocapOptions {
  bool enabled = false;
  double rate = 100.0;     // Hz, samples per second
  double noise_std = 0.0;  // m, standard deviation of the independent Gaussian noise on each axis of `frame`
  // s from a sample's measurement (its stamp) to its publication. Realised as a whole number of sample periods
  // (delaySamples()): a sample is published at the tick that takes the sample delaySamples() later.
  double delay = 0.0;
  int seed = 0;       // of the noise generator: a run's noise sequence is reproducible
  std::string frame;  // frame of the pose: the world frame (empty: the default) or the base frame
  Eigen::Vector3d marker_offset = Eigen::Vector3d::Zero();  // m, the marker's position in the tip frame

  // round(delay * rate): the periods between a sample and its publication.
  int delaySamples() const;
};

struct TendonStateOptions {
  bool enabled = false;
  double rate = 100.0;  // Hz
};

// Describes the first problem, or nothing. The delay is bounded (at most 10 s and 10000 queued samples) so that
// memory stays bounded; frames are checked by the caller, who knows them.
std::optional<std::string> validate(const MocapOptions& options);
std::optional<std::string> validate(const TendonStateOptions& options);

// The marker's pose as the motion-capture system reports it, in its frame.
class MocapSampler {
 public:
  // `frame_T_base`: the base frame in the mocap frame (the URDF mount for the world frame, identity for the base).
  MocapSampler(const MocapOptions& options, const Eigen::Isometry3d& frame_T_base);

  // For the tip pose `base_T_tip` (the tip frame in the base frame): the marker's pose in the mocap frame, its
  // position with noise (independent per axis), its orientation the tip frame's, exact.
  Eigen::Isometry3d sample(const Eigen::Isometry3d& base_T_tip);
  // The noise's standard deviation (m, validated by the caller) from the next sample on; the generator continues.
  void setNoiseStd(double noise_std) { noise_std_ = noise_std; }

 private:
  Eigen::Isometry3d frame_T_base_;
  Eigen::Vector3d marker_offset_;
  double noise_std_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

// A fixed latency in samples: push() returns the value pushed `length` pushes earlier, nothing while it fills.
template <typename T>
class DelayLine {
 public:
  explicit DelayLine(std::size_t length) : length_(length) {}

  std::optional<T> push(T value) {
    queue_.push_back(std::move(value));
    if (queue_.size() <= length_) return std::nullopt;
    T out = std::move(queue_.front());
    queue_.pop_front();
    return out;
  }

 private:
  std::size_t length_;
  std::deque<T> queue_;
};

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
