// Fuzzes kt_bag_report's bag reader (readSessionBag) on each input written to a file. Seeds: small bags of each
// kind, uncompressed, bz2 and lz4. Each input is refused with the reader's error (BagError) or read; nothing else may
// escape, and kt_cosserat_sim's structure and message checks before rosbag and roscpp see the bytes must keep them
// from crashing or allocating beyond the input's size (--max-alloc-mb).

#include <string>

#include "bag_report/session_bag.hpp"
#include "kt_common/testing/fuzz_driver.hpp"

namespace {

const std::string& scratchPath() {
  static const std::string path = kt_common::fuzz::scratchPath("session.bag");
  return path;
}

bool readInput(const std::string& input) {
  kt_common::fuzz::writeScratchFile(scratchPath(), input);
  try {
    kt_bringup::readSessionBag(scratchPath());
    return true;
  } catch (const kt_cosserat_sim::bag::BagError&) {
    return false;
  }
}

}  // namespace

int main(int argc, char** argv) {
  kt_common::fuzz::Target target;
  target.name = "session_bag";
  target.dictionary = {"op=",        "conn=", "size=", "count=", "compression=none", "compression=lz4", "index_pos=",
                       "chunk_pos=", "ver=",  "time=", "topic=", "/kt/limb_state",   "tendon1"};
  target.run = readInput;
  return kt_common::fuzz::fuzzMain(argc, argv, target);
}
