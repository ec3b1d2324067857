// Fuzzes the bag readers on each input written to a file: kt_calibrate's (readCalibrationBag, with the measured
// tensions and limb states and with the commands and mocap tips) and kt_bag_report's (readSessionBag). Seeds: small
// bags of each kind, uncompressed, bz2 and lz4. Each input is refused with the reader's error (SampleError, BagError)
// or read; nothing else may escape, and the structure check and the message checks before rosbag and roscpp see the
// bytes must keep them from crashing or allocating beyond the input's size (--max-alloc-mb).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "bag_report/session_bag.hpp"
#include "kt_cosserat_sim/calibration_bag.hpp"
#include "fuzz_driver.hpp"

namespace {

const std::string& scratchPath() {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("kt_fuzz_bag_" + std::to_string(::getpid()) + ".bag")).string();
  return path;
}

bool readCalibration(const std::string& tension_topic, const std::string& tip_topic) {
  try {
    const auto series = kt_cosserat_sim::calibration::readCalibrationBag(scratchPath(), tension_topic, tip_topic);
    for (std::size_t k = 1; k < series.tensions.size(); ++k) {
      if (series.tensions[k].time < series.tensions[k - 1].time) throw kt_fuzz::Finding("tensions out of time order");
    }
    return true;
  } catch (const kt_cosserat_sim::calibration::SampleError&) {
    return false;
  }
}

bool readInput(const std::string& input) {
  {
    std::ofstream out(scratchPath(), std::ios::binary | std::ios::trunc);
    out.write(input.data(), static_cast<std::streamsize>(input.size()));
    if (!out) throw std::runtime_error("fuzz_bag_readers: cannot write " + scratchPath());
  }
  bool accepted = readCalibration("/kt/tendon_states", "/kt/limb_state");
  accepted = readCalibration("/kt/tendon_command", "/kt/mocap/tip") || accepted;
  try {
    kt_bringup::readSessionBag(scratchPath());
    accepted = true;
  } catch (const kt_cosserat_sim::bag::BagError&) {
  }
  return accepted;
}

}  // namespace

int main(int argc, char** argv) {
  kt_fuzz::Target target;
  target.name = "bag_readers";
  target.dictionary = {"op=",        "conn=", "size=", "count=", "compression=none", "compression=lz4", "index_pos=",
                       "chunk_pos=", "ver=",  "time=", "topic=", "/kt/limb_state",   "tendon1"};
  target.run = readInput;
  const int status = kt_fuzz::fuzzMain(argc, argv, target);
  std::filesystem::remove(scratchPath());
  return status;
}
