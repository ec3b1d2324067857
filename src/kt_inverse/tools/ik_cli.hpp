// kt_ik: goal waypoints on stdin, the model's tensions and the simulated tip on stdout. The pieces of the tool,
// testable without a process.
//
// Contract (docs/exact_ik.md, kt_ik):
//   stdin   one goal waypoint per line, "x y z" in metres in limb_base; the sequence starts from the rest state
//           (tensions 0, the rest tip). Blank lines and '#' comments are skipped; line N is the N-th physical line.
//   stdout  per good goal: "T1 T2 T3 T4 x y z": the tensions (N, within [0, --max-tension]) the simulator then
//           applied, and the achieved tip (m, limb_base), 9 and 12 significant digits. The tensions are the model's
//           prediction refined on the limb model (TipRefiner, --redundancy) so that the tip reaches the goal, or,
//           with --no-refine, the prediction clamped into the box. Flushed after every goal. The applied tensions
//           and the achieved tip are the next goal's state (paper section V).
//           With --nearest: per good goal "x y z D": the nearest reachable tip (m) and its distance D (m) from the
//           goal, whether or not it is within the reach tolerance.
//   stderr  "line N: <problem>" for a malformed line (not three numbers), a non-finite coordinate, a goal the model
//           refuses ("the model refuses the goal: model input r_d.x = 1e+07 is outside the range the model accepts
//           ...": beyond a million training standard deviations, kMaxNormalizedInput, about 130 km for the shipped
//           models; or a non-finite prediction), a simulator failure, or, without refinement, a goal farther from
//           the base than the limb is long (out of reach); that line gives no output and leaves the state as it was
//           (tip, tensions, friction state; after a refused goal the model's history too, so that the lines after it
//           get exactly the answers they get without it), with every model, refined or not, with --nearest and with
//           friction. With refinement (not --nearest), a goal that no tensions within the limits reach within the
//           reach tolerance (--reach-tolerance M, default RefinerOptions::reach_tolerance, 0.05 mm: the model's
//           accuracy) gives "line N: unreachable, nearest reachable tip x y z at D mm" and still its stdout line: the
//           tensions of that nearest tip; a goal whose nearest tip is within the reach tolerance but farther than
//           kSettledDistance (0.01 mm) counts as reached and gives "line N: reached within the reach tolerance of
//           R mm: nearest reachable tip x y z at D mm" (exit status as for a reached goal).
//   exit    0 all lines good and reached; 2 some line rejected or failed (the others still processed in order);
//           3 no line rejected but some goal unreachable (answered with its nearest reachable tip); 1 usage error
//           or a model file that cannot be loaded, before any input is read.
//   flags   --model NAME|FILE (resolveModelPath; default: the shipped model of the variant, for a limb with tendon
//           friction the one trained for it, named on stderr: defaultModelFor), --variant
//           window|stream|ffnn (default: kDefaultVariant, or the kind of --model), --refine (default) /
//           --no-refine, --redundancy min_tension|min_change|pretension[=N] (default min_tension),
//           --reach-tolerance M (m, in [0, kMaxReachTolerance]), --nearest,
//           kt_forward's limb-model and simulator flags (--limb FILE, --fluid-density, --gravity, --nodes,
//           --extensible, --max-tension, --tendon-friction MU: the simulator and the refinement then carry the
//           friction state from line to line, IkRollout); with friction --maneuvers (default) / --no-maneuvers,
//           --print-commands, and the planner's experience: --experience FILE (default: the shipped one of the limb,
//           named on stderr), --no-experience, --save-experience FILE (written after the last line; exit 1 when it
//           cannot be, stdout complete).
#pragma once

#include <Eigen/Core>

#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "ik_rollout.hpp"
#include "kt_cosserat_sim/model_flags.hpp"
#include "kt_inverse/model_config.hpp"
#include "kt_inverse/tip_refiner.hpp"

namespace kt_inverse {
namespace cli {

struct IkOptions {
  kt_cosserat_sim::cli::ModelFlags model;
  std::string model_file;            ///< empty: the shipped model of the variant
  std::optional<ModelKind> variant;  ///< unset: the kind of model_file, or kDefaultVariant
  bool refine = true;                ///< --refine / --no-refine
  RefinerOptions refiner;            ///< --redundancy, --reach-tolerance
  bool nearest = false;              ///< --nearest: answer the nearest reachable tip of each goal
  /// --maneuvers (default) / --no-maneuvers: approach maneuvers under friction; the single command after the solved
  /// maneuvers' starts (the cheaper order for sequences of goals, docs/exact_ik.md)
  ManeuverOptions maneuvers = [] {
    ManeuverOptions o;
    o.single_first = false;
    return o;
  }();
  bool print_commands = false;  ///< --print-commands: every command of a maneuver on stdout
  /// --experience FILE: the planner's maneuver experience to start from (maneuver_experience.hpp); empty: the shipped
  /// one of the limb (learnShippedExperience), unless --no-experience
  std::string experience;
  bool no_experience = false;   ///< --no-experience: the planner starts without solved maneuvers
  std::string save_experience;  ///< --save-experience FILE: the planner's experience written there at the end
  bool help = false;
};

struct IkArgs {
  IkOptions options;
  std::string error;  ///< non-empty: usage error, exit status 1
};

/// argv without the program name; `extra` declares the options of a tool built on kt_ik's (the warm-start bench).
IkArgs parseIkArgs(const std::vector<std::string>& args,
                   const std::function<void(kt_common::cli::ArgParser&)>& extra = {});
/// --reach-tolerance's value (m, a finite number within [0, kMaxReachTolerance]) into options.reach_tolerance; the
/// problem otherwise (options unchanged). kt_ik's and kt_evaluate's flag.
std::optional<std::string> parseReachTolerance(const std::string& text, RefinerOptions& options);
std::string ikUsage(const std::string& program);

/// The model file (--model resolved by resolveModelPath, which throws std::invalid_argument for an unknown name;
/// without --model, defaultModelFor the limb of the model flags) and the kind it must hold (none when only --model
/// was given). `note`: why defaultModelFor chose its model (empty without --tendon-friction or with --model).
std::pair<std::string, std::optional<ModelKind>> resolveModel(const IkOptions& options, std::string* note = nullptr);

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

/// The rollout kt_ik runs for `options`: refining unless --no-refine.
IkRollout makeIkRollout(std::unique_ptr<TensionPredictor> predictor, const IkOptions& options);

/// Why `options.save_experience` cannot be written (an existing file, a device, a link, --experience's file), checked
/// before the run; nothing when it can or is not given.
std::optional<std::string> saveExperienceProblem(const IkOptions& options);
/// Gives the rollout's planner its starting experience: --experience's file (its problem is returned: the tool then
/// stops with status 1), or without --no-experience the shipped one of the limb (`note` says which, or why none).
/// Nothing for a rollout that makes no maneuvers (no refinement, no friction, --no-maneuvers).
std::optional<std::string> learnExperience(IkRollout& rollout, const IkOptions& options, std::string& note);
/// Writes the planner's experience to options.save_experience (when given); throws std::runtime_error.
void saveExperience(IkRollout& rollout, const IkOptions& options);

/// The tool on streams, from the rollout's current state; returns the exit status (0, 2 or 3). `nearest`: the
/// --nearest output (the rollout must refine).
/// `print_commands`: the --print-commands lines.
int runIk(IkRollout& rollout, std::istream& in, std::ostream& out, std::ostream& err, bool nearest = false,
          bool print_commands = false);

}  // namespace cli
}  // namespace kt_inverse
