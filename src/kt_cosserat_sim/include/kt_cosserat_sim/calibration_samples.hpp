// Where kt_calibrate's samples come from: a CSV of "T1 T2 T3 T4 x y z", or time series of tensions and tips (read
// from a bag by calibration_bag.hpp) paired by the quasi-static rule below. ROS-free.
#pragma once

#include "kt_cosserat_sim/calibration.hpp"

#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace calibration {

// A file that cannot give samples (malformed line, non-finite value, no data); the message names the line.
class SampleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// CSV: one sample a line, seven numbers T1 T2 T3 T4 (N) x y z (m) separated by commas and/or blanks; '#' to the end
// of the line is a comment, blank lines are skipped; the first non-blank line may be a header (a line in which no
// field is a number, e.g. "T1,T2,T3,T4,x,y,z"; a line with a mistyped number is an error, not a header). `source` names
// the input in messages ("samples.csv"); samples' `where` is "source:line". Throws SampleError for a line of another
// field count, a field that is not a number or not finite, or no samples.
// Bounds: at most kMaxSamples (calibration.hpp) samples and 4096 characters a line (kt_common's CSV reader), else
// SampleError.
std::vector<Sample> readSamplesCsv(std::istream& in, const std::string& source);

struct TimedTensions {
  double time = 0.0;  // s
  Tensions tensions = Tensions::Zero();
};
struct TimedTip {
  double time = 0.0;  // s
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
};

// The quasi-static pairing of a recording. A hold is a maximal run of consecutive tension messages that all stay
// within `tolerance` (per tendon) of the run's first one; it lasts from that first message to the first message of
// the next hold (the last one to the end of the recording). Its sample: the mean tensions of its messages and the
// mean of the tips stamped in [start + settle, end); a hold with fewer than min_tips such tips gives none (the limb
// had not settled, or the tips are missing).
struct PairingOptions {
  double settle = 0.5;      // s after a change before the tips count
  double tolerance = 0.01;  // N; measured tensions vary by their noise within a hold
  int min_tips = 3;
};
std::optional<std::string> validate(const PairingOptions& options);

struct Pairing {
  std::vector<Sample> samples;
  // Every hold in time order, the unsettled ones without a tip (has_tip false): what a fit with friction replays,
  // since the limb went through those commands too.
  std::vector<Sample> sequence;
  int holds = 0;            // all holds
  int holds_unsettled = 0;  // holds without min_tips tips after the settle time
};
// Both series in time order (as a bag gives them; throws std::invalid_argument otherwise).
Pairing pairQuasiStatic(const std::vector<TimedTensions>& tensions, const std::vector<TimedTip>& tips,
                        const PairingOptions& options);

}  // namespace calibration
}  // namespace kt_cosserat_sim
