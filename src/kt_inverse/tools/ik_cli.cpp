#include "ik_cli.hpp"

#include <cstdio>
#include <istream>
#include <ostream>
#include <sstream>
#include <utility>

#include "kt_common/output_file.hpp"
#include "kt_inverse/default_model.hpp"
#include "kt_inverse/maneuver_experience.hpp"

namespace kt_inverse {
namespace cli {

IkArgs parseIkArgs(const std::vector<std::string>& args, const std::function<void(kt_common::cli::ArgParser&)>& extra) {
  IkArgs result;
  IkOptions& o = result.options;
  result.error = kt_cosserat_sim::cli::parseToolArgs(args, o.model, o.help, [&](kt_common::cli::ArgParser& parser) {
    if (extra) extra(parser);
    using kt_common::cli::nonEmpty;
    using kt_common::cli::UsageError;
    parser.flag("--nearest", o.nearest);
    parser.flag("--print-commands", o.print_commands);
    parser.flag("--maneuvers", [&o] { o.maneuvers.enabled = true; });
    parser.flag("--no-maneuvers", [&o] { o.maneuvers.enabled = false; });
    parser.flag("--no-experience", o.no_experience);
    parser.option("--experience", nonEmpty("--experience", [&o](const std::string& value) { o.experience = value; }));
    parser.option("--save-experience",
                  nonEmpty("--save-experience", [&o](const std::string& value) { o.save_experience = value; }));
    parser.flag("--refine", [&o] { o.refine = true; });
    parser.flag("--no-refine", [&o] { o.refine = false; });
    parser.option("--model", nonEmpty("--model", [&o](const std::string& value) { o.model_file = value; }));
    parser.option("--reach-tolerance", nonEmpty("--reach-tolerance", [&o](const std::string& value) {
                    if (auto problem = parseReachTolerance(value, o.refiner))
                      throw UsageError("--reach-tolerance: " + *problem);
                  }));
    parser.option("--redundancy", nonEmpty("--redundancy", [&o](const std::string& value) {
                    if (auto problem = parseRedundancy(value, o.refiner)) throw UsageError("--redundancy: " + *problem);
                  }));
    parser.option("--variant", nonEmpty("--variant", [&o](const std::string& value) {
                    if (!(o.variant = parseVariant(value)))
                      throw UsageError("--variant: '" + value + "' is not one of window, stream, ffnn");
                  }));
  });
  if (result.error.empty() && !o.help) {
    if (o.nearest && !o.refine) {
      result.error = "--nearest needs the refinement (drop --no-refine)";
    } else if (auto problem = validate(o.refiner, o.model.model().max_tension)) {
      result.error = "--redundancy: " + *problem;
    } else if (!o.experience.empty() && o.no_experience) {
      result.error = "--experience and --no-experience exclude each other";
    } else if (!o.experience.empty() || !o.save_experience.empty()) {
      const char* flag = o.experience.empty() ? "--save-experience" : "--experience";
      if (o.model.model().tendon_friction == 0.0)
        result.error = std::string(flag) + " needs tendon friction (--tendon-friction, or a --limb with it): a " +
                       "frictionless limb makes no maneuvers";
      else if (!o.refine || !o.maneuvers.enabled)
        result.error = std::string(flag) + " needs the refinement's maneuvers (drop " +
                       (o.refine ? "--no-maneuvers" : "--no-refine") + ")";
    }
  }
  return result;
}

std::string ikUsage(const std::string& program) {
  std::ostringstream out;
  out << "usage: " << program << " [options] < goals.txt\n"
      << "\n"
      << "Inverse kinematics of the four-tendon limb with a trained model, closed through the simulator. Reads one\n"
      << "goal waypoint per line from stdin, \"x y z\" (metres, limb_base), starting from the rest state. For each\n"
      << "goal the model predicts the tendon tensions from the current state and the goal, the simulator applies\n"
      << "them (clamped into [0, --max-tension]), and stdout gets \"T1 T2 T3 T4 x y z\": the tensions (N) and the\n"
      << "achieved tip (m), which are the next goal's state. Blank lines and '#' comments are skipped.\n"
      << "\n"
      << "options:\n"
      << "  --model NAME|FILE      a shipped model's name (" << shippedModelDir() << "/NAME.ktw: kt_stream,\n"
      << "                         kt_stream_mixture_mu02, ...; models/README.md) or a weights file (a path with\n"
      << "                         a '/' or the .ktw suffix); default: the shipped model of the variant,\n"
      << "                         " << shippedModelPath(kDefaultVariant) << " for the default; with\n"
      << "                         --tendon-friction (or a --limb with it) the variant's shipped model trained\n"
      << "                         for that friction (the nearest), named on stderr\n"
      << "  --variant V            window (the paper's transformer), stream (KT-stream) or ffnn (the baseline);\n"
      << "                         default " << variantName(kDefaultVariant) << ", or the kind of --model\n"
      << "  --refine               refine the model's tensions on the limb model so that the tip reaches the goal\n"
      << "                         exactly (the default; docs/exact_ik.md)\n"
      << "  --no-refine            the model's raw prediction, clamped into [0, --max-tension]\n"
      << "  --redundancy R         how the refinement chooses among the tensions that reach the goal:\n"
      << "                         min_tension (least total tension, the default), min_change (closest to the\n"
      << "                         previous command), pretension[=N] (the slack tendon of each pair at N newtons)\n"
      << "  --reach-tolerance M    a goal whose nearest reachable tip is within M metres counts as reachable and\n"
      << "                         reached (default " << RefinerOptions{}.reach_tolerance
      << ", the model's accuracy; in [0, " << kMaxReachTolerance << "])\n"
      << "  --nearest              print \"x y z D\" per goal: the nearest reachable tip and its distance (m)\n"
      << "  --maneuvers            with --tendon-friction: a goal gets an approach maneuver, up to 3 commands: 0 N\n"
      << "                         (rest), a pull P past the goal, a release F onto it, unless a single command\n"
      << "                         reaches it first (the default; docs/exact_ik.md); stdout keeps one line per\n"
      << "                         goal (the last)\n"
      << "  --no-maneuvers         one command per goal (no intermediate motion)\n"
      << "  --print-commands       before a goal's line, one line \"approach T1 T2 T3 T4 x y z\" per earlier\n"
      << "                         command of its maneuver, in order: the command and the tip it left\n"
      << "  --experience FILE      with maneuvers: the solved maneuvers the planner starts from (a file of\n"
      << "                         --save-experience, of this limb); default: the shipped experience of the limb\n"
      << "                         when there is one (models/README.md), named on stderr\n"
      << "  --no-experience        with maneuvers: start without solved maneuvers (the first goals are slower)\n"
      << "  --save-experience FILE with maneuvers: after the last line, write the planner's solved maneuvers (the\n"
      << "                         ones it started from and this run's) to FILE, which must not exist\n"
      << kt_cosserat_sim::cli::modelFlagsHelp() << "  --help                 print this help and exit\n"
      << "\n"
      << "A malformed line, a non-finite coordinate, a goal the model refuses (beyond the range of its inputs, e.g.\n"
      << "1e7 m away), a failed solve or, with --no-refine, a goal out of reach (farther from the base than the\n"
      << "limb's length) prints \"line N: <problem>\" on stderr and skips that line: the state stays as it was and\n"
      << "the lines after it are answered as without it.\n"
      << "With refinement, a goal that no tensions within the limits reach (within --reach-tolerance) prints\n"
      << "\"line N: unreachable, nearest reachable tip x y z at D mm\" on stderr, and stdout still gets its line (the\n"
      << "tensions of that tip); a goal reached only within --reach-tolerance, not exactly, prints \"line N:\n"
      << "reached within the reach tolerance of R mm: nearest reachable tip x y z at D mm\" and counts as reached.\n"
      << "exit status: 0 all lines good, 2 some lines rejected or failed, 3 none rejected but some goals\n"
      << "unreachable, 1 usage error or unloadable model.\n";
  return out.str();
}

std::optional<std::string> parseReachTolerance(const std::string& text, RefinerOptions& options) {
  const std::optional<double> value = kt_common::parseFiniteDouble(text);
  if (!value) return "'" + text + "' is not a finite number of metres";
  if (auto problem = validateReachTolerance(*value)) return problem;
  options.reach_tolerance = *value;
  return std::nullopt;
}

namespace {

// --save-experience's file, which may not be --experience's.
kt_common::OutputTarget experienceTarget(const IkOptions& options) {
  kt_common::OutputTarget target;
  target.path = options.save_experience;
  if (!options.experience.empty()) target.inputs.push_back(options.experience);
  return target;
}

}  // namespace

std::optional<std::string> saveExperienceProblem(const IkOptions& options) {
  if (options.save_experience.empty()) return std::nullopt;
  if (auto problem = kt_common::outputProblem(experienceTarget(options))) return "--save-experience: " + *problem;
  return std::nullopt;
}

std::optional<std::string> learnExperience(IkRollout& rollout, const IkOptions& options, std::string& note) {
  note.clear();
  ManeuverPlanner* planner = rollout.planner();
  if (!planner) return std::nullopt;
  // Without friction or maneuvers the shipped experience is not read, and parseIkArgs refused --experience.
  if (options.experience.empty()) {
    if (!options.no_experience) note = learnShippedExperience(*planner, options.model.model()).note;
    return std::nullopt;
  }
  try {
    note = learnExperienceFile(*planner, options.experience).note;
  } catch (const ExperienceError& e) {
    return std::string("--experience ") + e.what();
  }
  return std::nullopt;
}

void saveExperience(IkRollout& rollout, const IkOptions& options) {
  if (options.save_experience.empty() || !rollout.planner()) return;
  kt_common::writeOutputBytes(experienceTarget(options), formatExperience(rollout.planner()->experience()));
}

std::pair<std::string, std::optional<ModelKind>> resolveModel(const IkOptions& options, std::string* note) {
  if (!options.model_file.empty()) return {resolveModelPath(options.model_file), options.variant};
  const ModelKind kind = options.variant.value_or(kDefaultVariant);
  DefaultModel chosen = defaultModelFor(options.model.model(), kind);
  if (note) *note = std::move(chosen.reason);
  return {chosen.path, kind};
}

GoalLine parseGoalLine(const std::string& line) {
  GoalLine result;
  std::string text = line.substr(0, line.find('#'));
  if (!text.empty() && text.back() == '\r') text.pop_back();
  std::istringstream fields(text);
  std::vector<std::string> tokens;
  for (std::string token; fields >> token;) tokens.push_back(token);
  if (tokens.empty()) return result;

  result.kind = GoalLine::Kind::kError;
  if (tokens.size() != 3) {
    result.problem = "expected a goal \"x y z\" (m), got " + std::to_string(tokens.size()) + " field" +
                     (tokens.size() == 1 ? "" : "s");
    return result;
  }
  static const char* const kAxis[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    const std::string& token = tokens[static_cast<std::size_t>(i)];
    const std::optional<double> value = kt_common::parseFiniteDouble(token);
    if (!value) {
      result.problem = std::string(kAxis[i]) + " ('" + token + "') is not a finite number";
      return result;
    }
    result.goal(i) = *value;
  }
  result.kind = GoalLine::Kind::kGoal;
  return result;
}

std::string formatIkResult(const Eigen::Vector4d& tensions, const Eigen::Vector3d& tip) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, "%.9g %.9g %.9g %.9g %.12g %.12g %.12g", tensions(0), tensions(1), tensions(2),
                tensions(3), tip.x(), tip.y(), tip.z());
  return buffer;
}

IkRollout makeIkRollout(std::unique_ptr<TensionPredictor> predictor, const IkOptions& options) {
  return IkRollout(std::move(predictor), options.model,
                   options.refine ? std::optional<RefinerOptions>(options.refiner) : std::nullopt, options.maneuvers);
}

int runIk(IkRollout& rollout, std::istream& in, std::ostream& out, std::ostream& err, bool nearest,
          bool print_commands) {
  int status = 0;
  bool unreachable = false;
  long line_number = 0;
  const auto reject = [&](const std::string& problem) {
    err << "line " << line_number << ": " << problem << '\n' << std::flush;
    status = 2;
  };
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    const GoalLine parsed = parseGoalLine(line);
    if (parsed.kind == GoalLine::Kind::kSkip) continue;
    if (parsed.kind == GoalLine::Kind::kError) {
      reject(parsed.problem);
      continue;
    }
    const double reach = parsed.goal.norm();
    if (!rollout.refines() && reach > rollout.limbLength()) {
      char problem[160];
      std::snprintf(problem, sizeof problem, "goal out of reach: %.6g m from the base, the limb is %.6g m long", reach,
                    rollout.limbLength());
      reject(problem);
      continue;
    }
    const RolloutStep step = rollout.step(parsed.goal);
    if (step.refused) {
      reject("the model refuses the goal: " + step.problem);
      continue;
    }
    if (!step.solved) {
      char tensions[128];
      std::snprintf(tensions, sizeof tensions, "%.6g %.6g %.6g %.6g", step.tensions(0), step.tensions(1),
                    step.tensions(2), step.tensions(3));
      reject(std::string("the simulator failed for the predicted tensions ") + tensions + ": " + step.problem);
      continue;
    }
    if (nearest) {
      char line[160];
      std::snprintf(line, sizeof line, "%.12g %.12g %.12g %.9g", step.refined->tip.x(), step.refined->tip.y(),
                    step.refined->tip.z(), step.refined->distance);
      out << line << '\n' << std::flush;
      continue;
    }
    // A goal reached only within the reach tolerance is said too, with its distance (nearer ones are reached as
    // exactly as the refiner settles, kSettledDistance).
    if (step.refined && (!step.refined->reachable || step.refined->distance > kSettledDistance)) {
      char tip[160], note[240];
      std::snprintf(tip, sizeof tip, "nearest reachable tip %.6f %.6f %.6f at %.3f mm", step.refined->tip.x(),
                    step.refined->tip.y(), step.refined->tip.z(), 1e3 * step.refined->distance);
      if (step.refined->reachable)
        std::snprintf(note, sizeof note, "reached within the reach tolerance of %.3f mm: %s",
                      1e3 * rollout.refinerOptions().reach_tolerance, tip);
      else
        std::snprintf(note, sizeof note, "unreachable, %s", tip);
      err << "line " << line_number << ": " << note << '\n' << std::flush;
      unreachable = unreachable || !step.refined->reachable;
    }
    if (print_commands && step.refined)
      for (std::size_t k = 0; k < step.approach_tips.size(); ++k)
        out << "approach " << formatIkResult(step.refined->approach[k], step.approach_tips[k]) << '\n';
    out << formatIkResult(step.tensions, step.tip) << '\n' << std::flush;
  }
  return status != 0 ? status : unreachable ? 3 : 0;
}

}  // namespace cli
}  // namespace kt_inverse
