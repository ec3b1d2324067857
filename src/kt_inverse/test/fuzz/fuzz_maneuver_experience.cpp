// Fuzzes the maneuver experience reader (maneuver_experience.hpp): parseExperience on each input. An accepted input
// must hold at most kMaxExperienceManeuvers maneuvers of finite numbers with no negative tension, and must read back
// the same, bit for bit, from formatExperience of what was read.

#include <sstream>
#include <string>
#include <vector>

#include "kt_common/testing/fuzz_driver.hpp"
#include "kt_inverse/maneuver_experience.hpp"

namespace {

using kt_inverse::SolvedManeuver;

std::vector<SolvedManeuver> parse(const std::string& text) {
  std::istringstream in(text);
  return kt_inverse::parseExperience(in, "fuzz");
}

bool same(const SolvedManeuver& a, const SolvedManeuver& b) {
  return a.release == b.release && a.overshoot == b.overshoot && a.tip == b.tip && a.jacobian == b.jacobian;
}

}  // namespace

int main(int argc, char** argv) {
  kt_common::fuzz::Target target;
  target.name = "maneuver_experience";
  target.dictionary = {",", "\n", "#", "-", "nan", "inf", "1e308", "0x1p-1074", "F1", "dz_dO4", "\r"};
  target.run = [](const std::string& input) {
    std::vector<SolvedManeuver> read;
    try {
      read = parse(input);
    } catch (const kt_inverse::ExperienceError&) {
      return false;
    }
    if (read.size() > kt_inverse::kMaxExperienceManeuvers)
      throw kt_common::fuzz::Finding("more maneuvers than kMaxExperienceManeuvers");
    for (const SolvedManeuver& m : read) {
      if (!m.release.allFinite() || !m.overshoot.allFinite() || !m.tip.allFinite() || !m.jacobian.allFinite())
        throw kt_common::fuzz::Finding("an accepted maneuver holds a number that is not finite");
      if ((m.release.array() < 0.0).any() || (m.overshoot.array() < 0.0).any())
        throw kt_common::fuzz::Finding("an accepted maneuver has a negative tension");
    }
    const std::vector<SolvedManeuver> again = parse(kt_inverse::formatExperience(read));
    if (again.size() != read.size()) throw kt_common::fuzz::Finding("formatExperience read back another count");
    for (std::size_t k = 0; k < read.size(); ++k)
      if (!same(read[k], again[k])) throw kt_common::fuzz::Finding("formatExperience read back other numbers");
    return true;
  };
  return kt_common::fuzz::fuzzMain(argc, argv, target);
}
