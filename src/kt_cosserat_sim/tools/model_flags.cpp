#include "model_flags.hpp"

#include "kt_cosserat_sim/shortest_decimal.hpp"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace kt_cosserat_sim {
namespace cli {

std::optional<double> parseDouble(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const char* begin = text.c_str();
  char* end = nullptr;
  // ERANGE is not looked at: it flags subnormal results too, which are accepted; overflow shows as an infinity.
  const double value = std::strtod(begin, &end);
  if (end == begin || *end != '\0') return std::nullopt;
  return value;
}

std::optional<double> parseFiniteDouble(const std::string& text) {
  const std::optional<double> value = parseDouble(text);
  if (!value || !std::isfinite(*value)) return std::nullopt;
  return value;
}

std::optional<int> parseInt(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(begin, &end, 10);
  if (end == begin || *end != '\0' || errno == ERANGE || value < INT_MIN || value > INT_MAX) return std::nullopt;
  return static_cast<int>(value);
}

std::optional<unsigned long long> parseUnsigned(const std::string& text) {
  if (text.empty() || text[0] == '-' || text[0] == '+') return std::nullopt;
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const unsigned long long value = std::strtoull(begin, &end, 10);
  if (end == begin || *end != '\0' || errno == ERANGE) return std::nullopt;
  return value;
}

LimbFile ModelFlags::effectiveLimb() const {
  LimbFile effective = limb;
  Environment& environment = effective.model.environment;
  if (fluid_density) environment.fluid_density = *fluid_density;
  if (gravity) environment.gravity = *gravity;
  if (extensible) effective.model.axial_law = AxialLaw::kExtensible;
  if (max_tension) effective.model.max_tension = *max_tension;
  if (tendon_friction) effective.model.tendon_friction = *tendon_friction;
  if (nodes) effective.solver.nodes = *nodes;
  return effective;
}

std::optional<std::string> ModelFlags::validate() const { return kt_cosserat_sim::validate(effectiveLimb()); }

std::optional<std::string> ModelFlags::accuracyWarning() const {
  const int count = solverOptions().nodes;
  if (count >= kMinAccurateNodes) return std::nullopt;
  return (nodes ? "--nodes " : "solver/nodes ") + std::to_string(count) + " is below " +
         std::to_string(kMinAccurateNodes) + ": tips may be off by more than 0.05 mm (2.1 mm at 10 nodes, 278 mm at 2)";
}

std::string ArgCursor::next() {
  std::string arg = args_[index_++];
  inline_value_.reset();
  if (arg.size() > 2 && arg.compare(0, 2, "--") == 0) {
    const auto equals = arg.find('=');
    if (equals != std::string::npos) {
      inline_value_ = arg.substr(equals + 1);
      arg.resize(equals);
    }
  }
  return arg;
}

std::optional<std::string> ArgCursor::value() {
  if (inline_value_) {
    std::optional<std::string> value = std::move(inline_value_);
    inline_value_.reset();
    return value;
  }
  if (done()) return std::nullopt;
  return args_[index_++];
}

namespace {

bool numberFlag(const std::string& flag, ArgCursor& cursor, std::optional<double>& target, std::string& error) {
  const auto text = cursor.value();
  if (!text) {
    error = flag + " needs a value";
    return false;
  }
  const auto value = parseFiniteDouble(*text);
  if (!value) {
    error = flag + ": '" + *text + "' is not a finite number";
    return false;
  }
  target = *value;
  return true;
}

}  // namespace

FlagResult parseModelFlag(const std::string& flag, ArgCursor& cursor, ModelFlags& flags, std::string& error) {
  struct NumberFlag {
    const char* name;
    std::optional<double>* target;
    bool zero_allowed;
    double max;
    const char* requirement;
  };
  const NumberFlag numbers[] = {
      {"--fluid-density", &flags.fluid_density, true, ModelFlagLimits::kMaxFluidDensity,
       "must be in [0, 25000] kg/m^3"},
      {"--gravity", &flags.gravity, true, ModelFlagLimits::kMaxGravity,
       "must be in [0, 100] m/s^2 (0 disables gravity)"},
      {"--max-tension", &flags.max_tension, false, ModelFlagLimits::kMaxTension, "must be in (0, 1000] N"},
      {"--tendon-friction", &flags.tendon_friction, true, 1.0, "must be in [0, 1]"},
  };
  for (const NumberFlag& number : numbers) {
    if (flag != number.name) continue;
    if (!numberFlag(flag, cursor, *number.target, error)) return FlagResult::kError;
    const double value = **number.target;
    if (value < 0.0 || (value == 0.0 && !number.zero_allowed) || value > number.max) {
      error = flag + " " + shortestDecimal(value) + " " + number.requirement;
      return FlagResult::kError;
    }
    return FlagResult::kParsed;
  }
  if (flag == "--limb") {
    const auto path = cursor.value();
    if (!path || path->empty()) {
      error = "--limb needs a limb file";
      return FlagResult::kError;
    }
    if (!flags.limb_path.empty()) {
      error = "--limb given twice ('" + flags.limb_path + "' and '" + *path + "')";
      return FlagResult::kError;
    }
    try {
      flags.limb = readLimbFile(*path);
    } catch (const LimbFileError& e) {
      error = e.what();
      return FlagResult::kError;
    }
    flags.limb_path = *path;
    return FlagResult::kParsed;
  }
  if (flag == "--nodes") {
    const auto text = cursor.value();
    if (!text) {
      error = "--nodes needs a value";
      return FlagResult::kError;
    }
    const auto value = parseInt(*text);
    if (!value || *value < 2 || *value > kMaxSolverNodes) {
      error = "--nodes: '" + *text + "' is not an integer in [2, " + std::to_string(kMaxSolverNodes) + "]";
      return FlagResult::kError;
    }
    flags.nodes = *value;
    return FlagResult::kParsed;
  }
  if (flag == "--extensible") {
    if (cursor.hasInlineValue()) {
      error = "--extensible takes no value";
      return FlagResult::kError;
    }
    flags.extensible = true;
    return FlagResult::kParsed;
  }
  return FlagResult::kNotAModelFlag;
}

std::string modelFlagsHelp() {
  const LimbFile defaults;
  std::ostringstream out;
  out << "  --limb FILE            the limb file: geometry, material, environment, axial law, max tension, solver\n"
      << "                         (kt_cosserat_sim/docs/limb_file.md); default: the library's limb, which is\n"
      << "                         kt_bringup/config/limb.yaml. The defaults below are the library's; each flag below\n"
      << "                         that is given replaces the file's value, whatever the order of the two\n"
      << "  --fluid-density KG_M3  density of the surrounding fluid (default "
      << defaults.model.environment.fluid_density << "; 0 = in air; at most " << ModelFlagLimits::kMaxFluidDensity
      << ")\n"
      << "  --gravity M_S2         gravitational acceleration along the limb file's gravity_direction (default "
      << defaults.model.environment.gravity << "; 0 disables gravity; at most " << ModelFlagLimits::kMaxGravity << ")\n"
      << "  --nodes N              backbone nodes from base to tip, both included (default " << defaults.solver.nodes
      << ", in [2, " << kMaxSolverNodes << "]);\n"
      << "                         below " << kMinAccurateNodes
      << " the tip may be off by more than 0.05 mm (a warning is printed)\n"
      << "  --extensible           linear extensible axial law E A eps3 = n3 (default: the file's axial_law,\n"
      << "                         inextensible by default)\n"
      << "  --max-tension N        largest admissible tendon tension in newtons (default " << defaults.model.max_tension
      << ", at most " << ModelFlagLimits::kMaxTension << ")\n"
      << "  --tendon-friction MU   capstan friction of the tendons in their sheaths, mu in [0, 1] (default "
      << defaults.model.tendon_friction << ": frictionless); with it the shape depends on whether each tendon was\n"
      << "                         last pulled or released (kt_cosserat_sim/docs/limb_model.md)\n"
      << "  numbers: decimal as strtod reads them; subnormals (1e-320) are accepted as finite values, magnitudes\n"
      << "           below them are 0, above the largest double infinite (rejected)\n";
  return out.str();
}

std::string parseToolArgs(const std::vector<std::string>& args, ModelFlags& flags, bool& help,
                          const ToolFlagParser& own) {
  ArgCursor cursor(args);
  std::string error;
  while (!cursor.done()) {
    const std::string flag = cursor.next();
    if (flag == "--help" || flag == "-h") {
      help = true;
      continue;
    }
    FlagResult parsed = own(flag, cursor, error);
    if (parsed == FlagResult::kNotAModelFlag) parsed = parseModelFlag(flag, cursor, flags, error);
    if (parsed == FlagResult::kError) return error;
    if (parsed == FlagResult::kNotAModelFlag)
      return (flag.rfind("-", 0) == 0 ? "unknown option '" : "unexpected argument '") + flag + "'";
  }
  if (!help) {
    if (auto problem = flags.validate()) return *problem;
  }
  return {};
}

}  // namespace cli
}  // namespace kt_cosserat_sim
