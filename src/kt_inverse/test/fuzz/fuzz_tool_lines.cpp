// Fuzzes the stdin line parsers of the tools: kt_forward's tension lines (parseTensionLine) and kt_ik's goal lines
// (parseGoalLine), each input split into lines as the tools read them. A line is skipped, parsed into finite values
// (tensions within [0, max_tension]) or rejected with a message; nothing is thrown.
#include <string>

#include "ik_cli.hpp"
#include "kt_common/testing/fuzz_driver.hpp"
#include "kt_cosserat_sim/forward_cli.hpp"

namespace {
constexpr double kMaxTension = 10.0;  // N, the tools' default --max-tension
}  // namespace

int main(int argc, char** argv) {
  kt_common::fuzz::Target target;
  target.name = "tool_lines";
  target.dictionary = {"nan",   "inf",  "-inf",    "1e308", "1e309", "-0", "1e-320", "4.9e-324",
                       "0x1p3", "#",    "\t",      "\r",    " ",     "10", "0.5",    "99999999999999999999",
                       "+1",    "1e38", "1.0e+38", "e",     "."};
  target.run = [](const std::string& input) {
    bool accepted = false;
    for (const std::string& line : kt_common::fuzz::splitLines(input)) {
      using kt_cosserat_sim::cli::TensionLine;
      const TensionLine tensions = kt_cosserat_sim::cli::parseTensionLine(line, kMaxTension);
      if (tensions.kind == TensionLine::Kind::kTensions) {
        accepted = true;
        if (!(tensions.tensions.array() >= 0.0).all() || !(tensions.tensions.array() <= kMaxTension).all())
          throw kt_common::fuzz::Finding("kt_forward accepted a tension outside [0, max_tension]");
      } else if (tensions.kind == TensionLine::Kind::kError && tensions.problem.empty()) {
        throw kt_common::fuzz::Finding("kt_forward rejected a line without saying why");
      }
      using kt_inverse::cli::GoalLine;
      const GoalLine goal = kt_inverse::cli::parseGoalLine(line);
      if (goal.kind == GoalLine::Kind::kGoal) {
        accepted = true;
        if (!goal.goal.allFinite()) throw kt_common::fuzz::Finding("kt_ik accepted a non-finite goal");
      } else if (goal.kind == GoalLine::Kind::kError && goal.problem.empty()) {
        throw kt_common::fuzz::Finding("kt_ik rejected a line without saying why");
      }
    }
    return accepted;
  };
  return kt_common::fuzz::fuzzMain(argc, argv, target);
}
