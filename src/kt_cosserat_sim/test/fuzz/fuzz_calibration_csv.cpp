// Fuzzes kt_calibrate's CSV reader (readSamplesCsv: separators, the header rule, comments, the bounds of a line and of
// the sample count). Each input is refused with a SampleError or gives between 1 and kMaxSamples samples whose values
// are all finite and whose `where` names their line.
#include <cmath>
#include <sstream>
#include <string>

#include "kt_common/testing/fuzz_driver.hpp"
#include "kt_cosserat_sim/calibration_samples.hpp"

int main(int argc, char** argv) {
  namespace calibration = kt_cosserat_sim::calibration;
  kt_common::fuzz::Target target;
  target.name = "calibration_csv";
  target.dictionary = {",",     " ", "\t", "\r",  "\n",  "#", "T1,T2,T3,T4,x,y,z", "nan", "inf", "-", "1e400", "1e-320",
                       "0x1p3", ".", "e",  "0.6", "1.5", ",,"};
  target.run = [](const std::string& input) {
    std::istringstream in(input);
    std::vector<calibration::Sample> samples;
    try {
      samples = calibration::readSamplesCsv(in, "fuzz");
    } catch (const calibration::SampleError&) {
      return false;
    }
    if (samples.empty() || samples.size() > calibration::kMaxSamples) {
      throw kt_common::fuzz::Finding("accepted " + std::to_string(samples.size()) + " samples");
    }
    for (const calibration::Sample& s : samples) {
      if (!s.tensions.allFinite() || !s.tip.allFinite())
        throw kt_common::fuzz::Finding(s.where + ": a non-finite value");
      if (s.where.rfind("fuzz:", 0) != 0) throw kt_common::fuzz::Finding("a sample without its line: " + s.where);
    }
    return true;
  };
  return kt_common::fuzz::fuzzMain(argc, argv, target);
}
