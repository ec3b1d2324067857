// Flags shared by the command-line tools (kt_forward, kt_dataset, kt_ik, kt_evaluate, kt_calibrate): the limb file
// (--limb FILE) and the few model settings that have their own flag, declared on kt_common's parser. SI units.
#pragma once

#include "kt_common/cli.hpp"
#include "kt_common/numbers.hpp"
#include "kt_cosserat_sim/limb_file.hpp"
#include "kt_cosserat_sim/limb_parameters.hpp"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace cli {

// The limb a tool runs: the library's defaults or the limb file of --limb FILE, and on top of it the older model
// flags. Order rule: a model flag given replaces the file's value whatever the order of the two on the command line
// (--gravity 0 --limb f.yaml is f.yaml in zero gravity); --extensible sets the extensible axial law (a file's
// extensible law cannot be switched off by a flag: edit the file).
struct ModelFlags {
  LimbFile limb;                          // the defaults, or the file of --limb
  std::string limb_path;                  // the file of --limb; empty: the library's defaults
  std::optional<double> fluid_density;    // --fluid-density, kg/m^3
  std::optional<double> gravity;          // --gravity, m/s^2; 0 disables gravity
  std::optional<int> nodes;               // --nodes
  bool extensible = false;                // --extensible
  std::optional<double> max_tension;      // --max-tension, N
  std::optional<double> tendon_friction;  // --tendon-friction, mu of the capstan law (tendon_friction.hpp)

  // The limb with the flags applied; model(), solverOptions() and solverKind() are its parts.
  LimbFile effectiveLimb() const;
  LimbModel model() const { return effectiveLimb().model; }
  SolverOptions solverOptions() const { return effectiveLimb().solver; }
  SolverKind solverKind() const { return limb.solver_kind; }
  // The first problem of the resulting model or solver options (e.g. --nodes 1), or nothing.
  std::optional<std::string> validate() const;
  // A warning for valid settings that give inaccurate answers (fewer than kMinAccurateNodes nodes), or nothing.
  std::optional<std::string> accuracyWarning() const;
};

// Bounds of the model flags: beyond them the limb is no longer the paper's (and the solver fails on nearly every
// configuration well before them: at fluid density 5000 kg/m^3 or gravity 50 m/s^2, 23 of 26 configurations).
struct ModelFlagLimits {
  static constexpr double kMaxFluidDensity = 25000.0;  // kg/m^3, above every liquid (mercury 13 534)
  static constexpr double kMaxGravity = 100.0;         // m/s^2, about 10 g
  static constexpr double kMaxTension = 1000.0;        // N, 100 times the paper's 10 N
};

// Declares the model flags on `parser`, stored into `flags`: --limb (read at once: a LimbFileError's message is the
// error), --fluid-density, --gravity, --nodes, --extensible, --max-tension, --tendon-friction.
void addModelFlags(kt_common::cli::ArgParser& parser, ModelFlags& flags);

// The argument parse of the simulator tools (kt_forward, kt_ik, kt_evaluate, kt_calibrate): `own` declares the
// tool's own options, then the model flags are added; unless --help was given, the model is validated at the end.
// Returns the first error, empty when the arguments are good.
std::string parseToolArgs(const std::vector<std::string>& args, ModelFlags& flags, bool& help,
                          const std::function<void(kt_common::cli::ArgParser&)>& own);

// The help text of the model flags, one flag per line, indented by two spaces.
std::string modelFlagsHelp();

}  // namespace cli
}  // namespace kt_cosserat_sim
