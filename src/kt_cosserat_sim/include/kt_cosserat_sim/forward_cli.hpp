// kt_forward: tendon tensions on stdin, tip positions on stdout. The pieces of the tool, testable without a process.
//
// Contract (docs/tools.md):
//   stdin   one configuration per line, "T1 T2 T3 T4" in newtons, separated by blanks or tabs.
//           Blank lines and comments ('#' to the end of the line) are skipped silently; they are not errors but
//           they count for the line numbers (line N is the N-th physical line of stdin, from 1).
//   stdout  one line "x y z" per good configuration: the tip in metres in limb_base, 12 significant digits.
//           With --backbone: one line "x y z" per backbone node from base (node 0) to tip, then one empty line,
//           for each good configuration (so blocks of --nodes lines separated by empty lines).
//           Output is flushed after every configuration, so the tool can be driven line by line through a pipe.
//   stderr  "line N: <problem>" for a malformed line (not four numbers), a non-finite, negative or above
//           --max-tension tension, and for a configuration the solver could not solve; that line gives no output.
//   exit    0 all lines good; 2 at least one line was rejected or failed (all other lines still processed in
//           order); 1 usage error (unknown flag, bad flag value, invalid model) before any input is read.
// Successive configurations warm-start the solver from the previous solution.
#pragma once

#include "kt_cosserat_sim/model_flags.hpp"

#include "kt_cosserat_sim/limb_parameters.hpp"

#include <Eigen/Core>

#include <iosfwd>
#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace cli {

struct ForwardOptions {
  ModelFlags model;
  bool backbone = false;
  bool print_limb = false;  // print the effective limb file (--limb and the model flags applied) and exit
  bool help = false;
};

struct ForwardArgs {
  ForwardOptions options;
  std::string error;  // non-empty: usage error, exit status 1
};

// argv without the program name.
ForwardArgs parseForwardArgs(const std::vector<std::string>& args);
std::string forwardUsage(const std::string& program);

struct TensionLine {
  enum class Kind { kSkip, kTensions, kError };
  Kind kind = Kind::kSkip;
  Tensions tensions = Tensions::Zero();
  std::string problem;  // for kError, without the "line N: " prefix
};

// Parses one input line (without its newline; a trailing '\r' is ignored) and checks the tensions against
// [0, max_tension].
TensionLine parseTensionLine(const std::string& line, double max_tension);

// "x y z" with 12 significant digits, no trailing newline.
std::string formatPoint(const Eigen::Vector3d& point);

// The whole tool on streams; returns the exit status (0 or 2). The options must be valid (see ModelFlags::validate).
int runForward(const ForwardOptions& options, std::istream& in, std::ostream& out, std::ostream& err);

}  // namespace cli
}  // namespace kt_cosserat_sim
