// Flags shared by the command-line tools (kt_forward, kt_dataset, kt_ik, kt_evaluate, kt_calibrate): the limb file
// (--limb FILE), the few model settings that have their own flag, and strict parsing of numbers. SI units.
#pragma once

#include "kt_cosserat_sim/limb_file.hpp"
#include "kt_cosserat_sim/limb_parameters.hpp"

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace kt_cosserat_sim {
namespace cli {

// The one number parser of the tools (flags and the lines of kt_forward, kt_ik, ...). Parses the whole of `text`
// (no trailing characters) as strtod does, "inf" and "nan" included; nullopt for anything else. Rule for magnitudes
// outside the normal range: a subnormal (1e-320) is accepted as the finite value it is, a number below the smallest
// subnormal (1e-400) is 0, a number above the largest double (1e400) is infinite (rejected by parseFiniteDouble and
// by the tensions' check).
std::optional<double> parseDouble(const std::string& text);
// parseDouble, and finite; nullopt otherwise.
std::optional<double> parseFiniteDouble(const std::string& text);
// Parses the whole of `text` as a base-10 integer that fits in an int; nullopt otherwise.
std::optional<int> parseInt(const std::string& text);
std::optional<unsigned long long> parseUnsigned(const std::string& text);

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

// Walks argv-style arguments. Supports "--flag VALUE" and "--flag=VALUE".
class ArgCursor {
 public:
  explicit ArgCursor(std::vector<std::string> args) : args_(std::move(args)) {}
  bool done() const { return index_ >= args_.size(); }
  // The name of the next argument ("--gravity" for "--gravity=3"); advances past it.
  std::string next();
  bool hasInlineValue() const { return inline_value_.has_value(); }
  // The value of the flag just returned by next(): the inline "=VALUE" or the following argument.
  std::optional<std::string> value();

 private:
  std::vector<std::string> args_;
  std::size_t index_ = 0;
  std::optional<std::string> inline_value_;
};

enum class FlagResult { kNotAModelFlag, kParsed, kError };

// Consumes `flag` (already returned by cursor.next()) when it is one of the model flags --limb (read at once: a
// LimbFileError's message is the error), --fluid-density, --gravity, --nodes, --extensible, --max-tension,
// --tendon-friction; `error`
// describes a bad value.
FlagResult parseModelFlag(const std::string& flag, ArgCursor& cursor, ModelFlags& flags, std::string& error);

// The argument loop of the simulator tools (kt_forward, kt_ik, kt_evaluate): --help / -h sets `help`; every other
// argument goes first to the tool's own `own` parser (kParsed, kError with `error` set, or kNotAModelFlag for "not
// mine"), then to parseModelFlag; anything else is "unknown option '...'" / "unexpected argument '...'". Unless
// --help was given, the model is validated at the end. Returns the first error, empty when the arguments are good.
using ToolFlagParser = std::function<FlagResult(const std::string& flag, ArgCursor& cursor, std::string& error)>;
std::string parseToolArgs(const std::vector<std::string>& args, ModelFlags& flags, bool& help,
                          const ToolFlagParser& own);

// The help text of the model flags, one flag per line, indented by two spaces.
std::string modelFlagsHelp();

}  // namespace cli
}  // namespace kt_cosserat_sim
