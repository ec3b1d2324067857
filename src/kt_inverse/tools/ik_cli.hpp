// kt_ik: goal waypoints on stdin, the model's tensions and the simulated tip on stdout. The pieces of the tool,
// testable without a process.
//
// Contract (issue 3, "kt_ik"):
//   stdin   one goal waypoint per line, "x y z" in metres in limb_base; the sequence starts from the rest state
//           (tensions 0, the rest tip). Blank lines and '#' comments are skipped; line N is the N-th physical line.
//   stdout  per good goal: "T1 T2 T3 T4 x y z": the tensions the model predicted (N, clamped into
//           [0, --max-tension]), which the simulator then applied, and the achieved tip (m, limb_base), 9 and 12
//           significant digits. Flushed after every goal. The applied tensions and the achieved tip are the next
//           goal's state (paper section V).
//   stderr  "line N: <problem>" for a malformed line (not three numbers), a non-finite coordinate, a goal farther
//           from the base than the limb is long (out of reach), or a simulator failure; that line gives no output
//           and leaves the state as it was.
//   exit    0 all lines good; 2 some line rejected or failed (the others still processed in order); 1 usage error
//           or a model file that cannot be loaded, before any input is read.
//   flags   --model FILE (default: the shipped model of the variant), --variant window|stream|ffnn (default:
//           kDefaultVariant, or the kind of --model), kt_forward's simulator flags (--fluid-density, --gravity,
//           --nodes, --extensible, --max-tension).
#pragma once

#include <Eigen/Core>

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "ik_rollout.hpp"
#include "kt_inverse/model_config.hpp"
#include "model_flags.hpp"

namespace kt_inverse {
namespace cli {

struct IkOptions {
  kt_cosserat_sim::cli::ModelFlags model;
  std::string model_file;            ///< empty: the shipped model of the variant
  std::optional<ModelKind> variant;  ///< unset: the kind of model_file, or kDefaultVariant
  bool help = false;
};

struct IkArgs {
  IkOptions options;
  std::string error;  ///< non-empty: usage error, exit status 1
};

/// argv without the program name.
IkArgs parseIkArgs(const std::vector<std::string>& args);
std::string ikUsage(const std::string& program);

/// The model file and the kind it must hold (none when only --model was given).
std::pair<std::string, std::optional<ModelKind>> resolveModel(const IkOptions& options);

struct GoalLine {
  enum class Kind { kSkip, kGoal, kError };
  Kind kind = Kind::kSkip;
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  std::string problem;  ///< for kError, without the "line N: " prefix
};

/// Parses one input line (without its newline; a trailing '\r' is ignored).
GoalLine parseGoalLine(const std::string& line);

/// "T1 T2 T3 T4 x y z", no trailing newline.
std::string formatIkResult(const Eigen::Vector4d& tensions, const Eigen::Vector3d& tip);

/// The tool on streams, from the rollout's current state; returns the exit status (0 or 2).
int runIk(IkRollout& rollout, std::istream& in, std::ostream& out, std::ostream& err);

}  // namespace cli
}  // namespace kt_inverse
