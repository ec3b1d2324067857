#include "kt_cosserat_sim/model_flags.hpp"

#include "kt_cosserat_sim/shortest_decimal.hpp"

#include <sstream>

namespace kt_cosserat_sim {
namespace cli {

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

void addModelFlags(kt_common::cli::ArgParser& parser, ModelFlags& flags) {
  using kt_common::cli::UsageError;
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
    parser.option(number.name, [number](const std::string& text) {
      const std::string flag = number.name;
      const auto value = kt_common::parseFiniteDouble(text);
      if (!value) throw UsageError(flag + ": '" + text + "' is not a finite number");
      if (*value < 0.0 || (*value == 0.0 && !number.zero_allowed) || *value > number.max)
        throw UsageError(flag + " " + shortestDecimal(*value) + " " + number.requirement);
      *number.target = *value;
    });
  }
  const std::string no_limb = "--limb needs a limb file";
  parser.option(
      "--limb",
      [&flags, no_limb](const std::string& path) {
        if (path.empty()) throw UsageError(no_limb);
        if (!flags.limb_path.empty())
          throw UsageError("--limb given twice ('" + flags.limb_path + "' and '" + path + "')");
        try {
          flags.limb = readLimbFile(path);
        } catch (const LimbFileError& e) {
          throw UsageError(e.what());
        }
        flags.limb_path = path;
      },
      no_limb);
  parser.option("--nodes", [&flags](const std::string& text) {
    const auto value = kt_common::parseInt(text);
    if (!value || *value < 2 || *value > kMaxSolverNodes)
      throw UsageError("--nodes: '" + text + "' is not an integer in [2, " + std::to_string(kMaxSolverNodes) + "]");
    flags.nodes = *value;
  });
  parser.flag("--extensible", flags.extensible);
}

std::string modelFlagsHelp() {
  const LimbFile defaults;
  std::ostringstream out;
  out << "  --limb FILE            the limb file: geometry, material, environment, axial law, max tension, solver\n"
      << "                         (kt_cosserat_sim/docs/limb_file.md); default: the library's limb, which is\n"
      << "                         kt_cosserat_sim/config/limb.yaml. The defaults below are the library's; each flag\n"
      << "                         below that is given replaces the file's value, whatever the order of the two\n"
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
                          const std::function<void(kt_common::cli::ArgParser&)>& own) {
  kt_common::cli::ArgParser parser;
  own(parser);
  addModelFlags(parser, flags);
  const std::string error = parser.parse(args, help);
  if (!error.empty() || help) return error;
  if (auto problem = flags.validate()) return *problem;
  return {};
}

}  // namespace cli
}  // namespace kt_cosserat_sim
