#include "kt_cosserat_sim/limb_parameters.hpp"

#include "kt_cosserat_sim/shortest_decimal.hpp"

#include <cmath>
#include <string>

namespace kt_cosserat_sim {
namespace {

bool positiveFinite(double value) { return std::isfinite(value) && value > 0.0; }

std::string describe(const char* name, double value, const std::string& requirement) {
  return std::string(name) + " = " + shortestDecimal(value) + " must be " + requirement;
}

}  // namespace

std::optional<std::string> validate(const LimbModel& model) {
  const LimbGeometry& g = model.geometry;
  const LimbMaterial& mat = model.material;
  const Environment& env = model.environment;
  const std::pair<const char*, double> positives[] = {
      {"length", g.length},
      {"base_diameter", g.base_diameter},
      {"tip_diameter", g.tip_diameter},
      {"youngs_modulus", mat.youngs_modulus},
      {"density", mat.density},
      {"max_tension", model.max_tension},
  };
  for (const auto& [name, value] : positives) {
    if (!positiveFinite(value)) return describe(name, value, "positive and finite");
  }
  const std::pair<const char*, double> non_negatives[] = {
      {"tendon_offset_base", g.tendon_offset_base},
      {"tendon_offset_tip", g.tendon_offset_tip},
      {"fluid_density", env.fluid_density},
      {"gravity", env.gravity},
  };
  for (const auto& [name, value] : non_negatives) {
    if (!std::isfinite(value) || value < 0.0) return describe(name, value, "non-negative and finite");
  }
  if (g.tendon_offset_base >= 0.5 * g.base_diameter) {
    return describe("tendon_offset_base", g.tendon_offset_base, "inside the base cross-section");
  }
  if (g.tendon_offset_tip >= 0.5 * g.tip_diameter) {
    return describe("tendon_offset_tip", g.tendon_offset_tip, "inside the tip cross-section");
  }
  for (double angle : g.tendon_angle) {
    if (!std::isfinite(angle)) return describe("tendon_angle", angle, "finite");
  }
  if (!std::isfinite(mat.poisson_ratio) || mat.poisson_ratio <= -1.0 || mat.poisson_ratio > 0.5) {
    return describe("poisson_ratio", mat.poisson_ratio, "in (-1, 0.5]");
  }
  if (!(model.tendon_friction >= 0.0 && model.tendon_friction <= 1.0)) {
    return describe("tendon_friction", model.tendon_friction, "in [0, 1]");
  }
  // Any finite non-zero vector is a direction (gravityUnit() normalises (1e300, 0, 0) and (1e-300, 0, 0) alike).
  if (env.hasGravity() && !(env.gravity_direction.allFinite() && !env.gravity_direction.isZero(0.0))) {
    const Eigen::Vector3d& d = env.gravity_direction;
    return "gravity_direction = (" + shortestDecimal(d.x()) + ", " + shortestDecimal(d.y()) + ", " +
           shortestDecimal(d.z()) + ") must be a finite non-zero vector";
  }
  return std::nullopt;
}

std::optional<std::string> validate(const SolverOptions& options) {
  if (options.nodes < 2 || options.nodes > kMaxSolverNodes) {
    return "nodes = " + std::to_string(options.nodes) + " must be in [2, " + std::to_string(kMaxSolverNodes) + "]";
  }
  if (!(options.tolerance >= kMinSolverTolerance && options.tolerance <= kMaxSolverTolerance)) {
    return describe("tolerance", options.tolerance,
                    "in [" + shortestDecimal(kMinSolverTolerance) + ", " + shortestDecimal(kMaxSolverTolerance) +
                        "] N m (below it double precision cannot reach the residual)");
  }
  if (options.max_iterations < 1 || options.max_iterations > kMaxSolverIterations) {
    return "max_iterations = " + std::to_string(options.max_iterations) + " must be in [1, " +
           std::to_string(kMaxSolverIterations) + "]";
  }
  if (!(options.min_stretch > 0.0 && options.min_stretch < 1.0)) {
    return describe("min_stretch", options.min_stretch, "in (0, 1)");
  }
  return std::nullopt;
}

std::optional<std::string> validateTensions(const Tensions& tensions, double max_tension) {
  for (int i = 0; i < kTendonCount; ++i) {
    const double T = tensions(i);
    const std::string tendon = "tension of tendon " + std::to_string(i + 1) + " is ";
    if (!std::isfinite(T)) return tendon + "not finite (" + shortestDecimal(T) + ")";
    if (T < 0.0) return tendon + "negative (" + shortestDecimal(T) + " N); tendons can only pull";
    if (T > max_tension) {
      return tendon + shortestDecimal(T) + " N, above the maximum of " + shortestDecimal(max_tension) + " N";
    }
  }
  return std::nullopt;
}

}  // namespace kt_cosserat_sim
