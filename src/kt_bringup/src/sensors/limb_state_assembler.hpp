// limb_state_assembler's logic without ROS: a real limb's sensors (a motion-capture marker on the tip disc, load
// cells on the tendons) become the kt_msgs/LimbState that kt_inverse_node runs on.
//
// Every message is checked on its own before it is paired (checkMarker, checkTensions): a non-finite value, a
// negative tension, a tension above max_tension, a tip beyond max_tip_distance from the base, a missing tendon name
// or a frame tf2 cannot transform is malformed (an ERROR on /diagnostics),
// a stamp not after the input's previous one, older than max_age or more than max_age ahead of the clock is a timing
// problem (a WARN). Only checked messages reach the pairing (message_filters' ApproximateTime in the node), so one
// bad message never disturbs the pairing of the good ones after it: an out-of-order or future stamp would otherwise
// stall it. A pair (assemble) is published when its stamps are at most max_interval apart and neither is older than
// max_age; its stamp is the older of the two, so that "measured after the command" (kt_inverse_node's executor)
// holds for both the tip and the tensions.
//
// Stamps are nanoseconds on the clock of the measurements (ros::Time in the node); `now_ns` is that clock now.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace kt_bringup {
namespace sensors {

enum class TensionSource { kJointState, kTendonForces };

struct AssemblerOptions {
  std::string base_frame = "limb_base";  // frame of the published state (the IK node's base_frame)
  // m, the tip's position in the marker's frame (e.g. a marker on the tip disc, a known distance off the axis).
  Eigen::Vector3d tip_offset = Eigen::Vector3d::Zero();
  TensionSource tension_source = TensionSource::kJointState;
  // JointState joint names of tendons 1..4 (kt_msgs/TendonForces order); any order in the message, others ignored.
  std::array<std::string, 4> tendon_names = {"tendon1", "tendon2", "tendon3", "tendon4"};
  double max_interval = 0.01;  // s, the largest difference between the stamps of a tip and tensions that pair
  double max_age = 0.25;       // s, staleness limit: older measurements are not used, and no state for so long warns
  // Plausibility bounds of a measurement: a tip farther from base_frame's origin than max_tip_distance (m) or a
  // tension above max_tension (N) is a sensor or driver fault, not a state of the limb. The defaults allow twice the
  // shipped limb (0.6 m long, 10 N): set them to a limb of other size.
  double max_tip_distance = 1.2;
  double max_tension = 20.0;
};

/// The first problem of the options, or nothing.
std::optional<std::string> validate(const AssemblerOptions& options);

enum class Severity { kOk = 0, kWarn = 1, kError = 2 };

struct Problem {
  Severity severity = Severity::kWarn;
  std::string reason;
};

/// The marker's pose in the base frame (after tf2).
struct MarkerPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // m
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // of the marker's frame
  std::int64_t stamp_ns = 0;
};

/// A checked tip: the tip's position (m, base frame) and the marker's orientation (unit quaternion).
struct TipSample {
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  std::int64_t stamp_ns = 0;
};

struct TensionSample {
  Eigen::Vector4d tension = Eigen::Vector4d::Zero();  // N, tendons 1..4
  std::int64_t stamp_ns = 0;
};

/// The assembled limb state: tip and orientation from the tip sample, tensions from the tension sample.
struct AssembledState {
  TipSample tip;
  Eigen::Vector4d tension = Eigen::Vector4d::Zero();
  std::int64_t stamp_ns = 0;  // the older of the two stamps
};

/// The efforts of `tendon_names` (tendons 1..4) in a JointState's `names` / `effort` (any order, other joints
/// ignored). Malformed: a tendon missing or named twice, fewer efforts than names.
std::optional<Problem> tensionsFromJointState(const std::vector<std::string>& names, const std::vector<double>& effort,
                                              const std::array<std::string, 4>& tendon_names, Eigen::Vector4d& tension);

/// What /diagnostics says (report()).
struct Health {
  Severity level = Severity::kOk;
  std::string message;
  unsigned long published = 0, malformed = 0, timing = 0;  // totals since start
};

class LimbStateAssembler {
 public:
  /// Throws std::invalid_argument for options that fail validate().
  explicit LimbStateAssembler(const AssemblerOptions& options);

  /// Checks a marker pose (base frame) and turns it into the tip: nothing and `tip` set, or the problem (recorded).
  std::optional<Problem> checkMarker(const MarkerPose& marker, std::int64_t now_ns, TipSample& tip);
  /// Checks tensions (N, tendons 1..4): nothing, or the problem (recorded).
  std::optional<Problem> checkTensions(const TensionSample& tensions, std::int64_t now_ns);
  /// A paired tip and tensions: nothing and `state` set (counted as published), or the problem (recorded).
  std::optional<Problem> assemble(const TipSample& tip, const TensionSample& tensions, std::int64_t now_ns,
                                  AssembledState& state);
  /// Records a problem found outside (tf2 cannot transform the marker's frame, a JointState without the tendons).
  void record(const Problem& problem);

  /// The health at now_ns, from what happened since the previous report: problems (malformed: ERROR; timing: WARN),
  /// no input yet, or no state for max_age (WARN); OK otherwise. Resets the "since the previous report" counts.
  Health report(std::int64_t now_ns);
  /// Why no state was published for max_age (missing or stale inputs), or nothing while states flow.
  std::optional<std::string> staleness(std::int64_t now_ns) const;

  const AssemblerOptions& options() const { return options_; }

 private:
  std::optional<Problem> checkStamp(const char* what, std::int64_t stamp_ns, std::optional<std::int64_t>& last,
                                    std::int64_t now_ns);
  std::optional<Problem> fail(Problem problem);

  AssemblerOptions options_;
  std::int64_t max_age_ns_;
  std::int64_t max_interval_ns_;
  std::optional<std::int64_t> last_tip_ns_, last_tension_ns_;  // stamps of the last accepted inputs
  std::optional<std::int64_t> last_state_ns_;                  // clock time of the last published state
  std::optional<std::int64_t> last_tip_arrival_ns_, last_tension_arrival_ns_;
  unsigned long published_ = 0, malformed_ = 0, timing_ = 0;
  unsigned long reported_malformed_ = 0, reported_timing_ = 0;
  std::string last_malformed_, last_timing_;
};

}  // namespace sensors
}  // namespace kt_bringup
