// Fuzzes kt_calibrate's bag reader on each input written to a file (readCalibrationBag, with the measured tensions
// and limb states and with the commands and mocap tips). Seeds: small bags of each kind, uncompressed, bz2 and lz4.
// Each input is refused with the reader's error (SampleError) or read; nothing else may escape, and the structure
// check and the message checks before rosbag and roscpp see the bytes must keep them from crashing or allocating
// beyond the input's size (--max-alloc-mb).

#include <string>

#include "kt_common/testing/fuzz_driver.hpp"
#include "kt_cosserat_sim/calibration_bag.hpp"

namespace {

const std::string& scratchPath() {
  static const std::string path = kt_common::fuzz::scratchPath("calibration.bag");
  return path;
}

bool readCalibration(const std::string& tension_topic, const std::string& tip_topic) {
  try {
    const auto series = kt_cosserat_sim::calibration::readCalibrationBag(scratchPath(), tension_topic, tip_topic);
    for (std::size_t k = 1; k < series.tensions.size(); ++k) {
      if (series.tensions[k].time < series.tensions[k - 1].time) {
        throw kt_common::fuzz::Finding("tensions out of time order");
      }
    }
    return true;
  } catch (const kt_cosserat_sim::calibration::SampleError&) {
    return false;
  }
}

bool readInput(const std::string& input) {
  kt_common::fuzz::writeScratchFile(scratchPath(), input);
  bool accepted = readCalibration("/kt/tendon_states", "/kt/limb_state");
  accepted = readCalibration("/kt/tendon_command", "/kt/mocap/tip") || accepted;
  return accepted;
}

}  // namespace

int main(int argc, char** argv) {
  kt_common::fuzz::Target target;
  target.name = "calibration_bag";
  target.dictionary = {"op=",        "conn=", "size=", "count=", "compression=none", "compression=lz4", "index_pos=",
                       "chunk_pos=", "ver=",  "time=", "topic=", "/kt/limb_state",   "tendon1"};
  target.run = readInput;
  return kt_common::fuzz::fuzzMain(argc, argv, target);
}
