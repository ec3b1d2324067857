// Fuzzes the CSV readers of kt_bringup's tendon_sequence.cpp: the tendon sequence of tendon_sequence_player
// (parseTendonSequence), which must accept only steps of four finite tensions in [0, max_tension] or throw its
// SequenceError naming the line, and the demo's tip record (readTipCsvFile, on the input as a file), which accepts
// its own format or throws std::runtime_error.

#include <sstream>
#include <stdexcept>
#include <string>

#include "kt_common/testing/fuzz_driver.hpp"
#include "tendon_sequence.hpp"

namespace {

constexpr double kMaxTension = 10.0;  // N, the tools' default --max-tension

const std::string& scratchPath() {
  static const std::string path = kt_common::fuzz::scratchPath("tip_record.csv");
  return path;
}

bool parseSequence(const std::string& input) {
  std::vector<kt_bringup::TendonStep> steps;
  try {
    std::istringstream in(input);
    steps = kt_bringup::parseTendonSequence(in, "fuzz", kMaxTension);
  } catch (const kt_bringup::SequenceError&) {
    return false;
  }
  if (steps.empty()) throw kt_common::fuzz::Finding("parseTendonSequence returned no steps without an error");
  for (const auto& step : steps) {
    for (double t : step.tension) {
      if (!(t >= 0.0 && t <= kMaxTension))
        throw kt_common::fuzz::Finding("a tension outside [0, max_tension] accepted");
    }
  }
  return true;
}

bool readRecord(const std::string& input) {
  kt_common::fuzz::writeScratchFile(scratchPath(), input);
  try {
    kt_bringup::readTipCsvFile(scratchPath());
  } catch (const std::runtime_error&) {
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  kt_common::fuzz::Target target;
  target.name = "tendon_sequence";
  target.dictionary = {"label,T1,T2,T3,T4", "step,", "nan", "inf", "1e308", "-0", "1e-320", "10",
                       "10.0000001",        "#",     ",",   ",,",  "\r\n",  " ",  "\"",     "-1",
                       "2147483648",        "1e10"};
  target.run = [](const std::string& input) {
    const bool sequence = parseSequence(input);
    return readRecord(input) || sequence;
  };
  return kt_common::fuzz::fuzzMain(argc, argv, target);
}
