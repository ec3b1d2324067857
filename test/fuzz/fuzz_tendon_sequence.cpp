// Fuzzes the tendon sequence CSV parser of tendon_sequence_player (kt_bringup's parseTendonSequence): it must accept
// only steps of four finite tensions in [0, max_tension], or throw its SequenceError naming the line.
#include <sstream>
#include <string>

#include "fuzz_driver.hpp"
#include "tendon_sequence.hpp"

namespace {
constexpr double kMaxTension = 10.0;  // N, the tools' default --max-tension
}  // namespace

int main(int argc, char** argv) {
  kt_fuzz::Target target;
  target.name = "tendon_sequence";
  target.dictionary = {"label,T1,T2,T3,T4",
                       "nan",
                       "inf",
                       "1e308",
                       "-0",
                       "1e-320",
                       "10",
                       "10.0000001",
                       "#",
                       ",",
                       ",,",
                       "\r\n",
                       " ",
                       "\"",
                       "step",
                       "-1"};
  target.run = [](const std::string& input) {
    std::vector<kt_bringup::TendonStep> steps;
    try {
      std::istringstream in(input);
      steps = kt_bringup::parseTendonSequence(in, "fuzz", kMaxTension);
    } catch (const kt_bringup::SequenceError&) {
      return false;
    }
    if (steps.empty()) throw kt_fuzz::Finding("parseTendonSequence returned no steps without an error");
    for (const auto& step : steps) {
      for (double t : step.tension) {
        if (!(t >= 0.0 && t <= kMaxTension)) throw kt_fuzz::Finding("a tension outside [0, max_tension] accepted");
      }
    }
    return true;
  };
  return kt_fuzz::fuzzMain(argc, argv, target);
}
