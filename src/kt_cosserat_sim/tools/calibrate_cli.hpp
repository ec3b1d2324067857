// kt_calibrate: fits the limb model to measured tips (calibration.hpp) from a CSV or a bag, prints the fitted values
// with standard errors and the tip errors before and after, and writes the calibrated limb file (and the mount as
// URDF). Its pieces, testable without a process. Reference: docs/calibration.md.
//
// Exit status: 0 fitted (and the outputs written); 1 usage error (unknown flag, bad value, missing input), before
// any work; 2 the data or the limb file refused (malformed or invalid samples, too few, too many failed solves,
// parameters the data do not determine, an unreadable limb file or bag) or an output that cannot be written.
#pragma once

#include "kt_cosserat_sim/calibration.hpp"
#include "kt_cosserat_sim/calibration_samples.hpp"
#include "kt_cosserat_sim/model_flags.hpp"

#include <iosfwd>
#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace cli {

struct CalibrateOptions {
  ModelFlags model;  // --limb FILE and the model flags: the start limb
  std::string csv;
  std::string bag;
  std::string tension_topic = "/kt/tendon_command";
  std::string tip_topic = "/kt/mocap/tip";
  calibration::PairingOptions pairing;
  calibration::CalibrationOptions fit;
  std::string out;          // the calibrated limb file
  std::string urdf_out;     // the mount as a URDF (needs --fit mount)
  std::string report;       // per-sample tip errors, CSV
  std::string mount_frame;  // the URDF's parent link: default the bag's tip frame, else "world"
  bool force = false;
  bool help = false;
};

struct CalibrateArgs {
  CalibrateOptions options;
  std::string error;  // non-empty: usage error, exit status 1
};

// argv without the program name.
CalibrateArgs parseCalibrateArgs(const std::vector<std::string>& args);
std::string calibrateUsage(const std::string& program);

// The URDF of a calibrated limb: `parent` -> limb_base (fixed, the fitted mount) -> limb_tip (floating, the nominal
// shape at (L, 0, 0)), the tree limb_sim_node reads from robot_description (urdf/limb.urdf without its visuals).
// Checked by reading it back with the node's reader before it is returned.
std::string calibratedUrdf(const Eigen::Isometry3d& mount, double length, const std::string& parent);

// The whole tool; progress on `err`, results on `out`. Returns the exit status.
int runCalibrate(const CalibrateOptions& options, std::ostream& out, std::ostream& err);

}  // namespace cli
}  // namespace kt_cosserat_sim
