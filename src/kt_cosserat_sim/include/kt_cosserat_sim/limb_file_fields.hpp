// The one list of the limb file's fields (docs/limb_file.md): key, kind and the member it sets. The YAML reader and
// writer (limb_file.cpp), compareLimbModels and the ROS parameter reader of the nodes (readLimbModel) all walk this
// list, so a new parameter is added here once and every reader, the writer and the comparison know it.
// ROS-free, header-only.
#pragma once

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/limb_parameters.hpp"

#include <cstddef>

namespace kt_cosserat_sim {

// The spelling of an enumerated value in the file.
template <typename Enum>
struct EnumName {
  const char* name;
  Enum value;
};

inline constexpr EnumName<AxialLaw> kAxialLawNames[] = {{"inextensible", AxialLaw::kInextensible},
                                                        {"extensible", AxialLaw::kExtensible}};
inline constexpr EnumName<SolverKind> kSolverKindNames[] = {{"two_stage", SolverKind::kTwoStage},
                                                            {"shooting", SolverKind::kShooting}};

template <typename Enum, std::size_t N>
constexpr const char* nameOf(Enum value, const EnumName<Enum> (&names)[N]) {
  for (const EnumName<Enum>& entry : names) {
    if (entry.value == value) return entry.name;
  }
  return "";
}

// The keys' sections: "geometry/length" is the key length of the map geometry.
inline constexpr const char* kLimbFileSections[] = {"geometry", "material", "environment", "solver"};

// Calls, in the file's order, for every LimbModel parameter (Model is LimbModel or const LimbModel):
//   visitor.real(key, double&)                        a number
//   visitor.reals(key, double* values, std::size_t n)  a list of exactly n numbers
//   visitor.choice(key, Enum&, const EnumName<Enum> (&names)[N])  one of the names
// (const double& and const Enum& for a const model).
template <typename Model, typename Visitor>
void visitLimbModelFields(Model& model, Visitor&& visitor) {
  auto& g = model.geometry;
  visitor.real("geometry/length", g.length);
  visitor.real("geometry/base_diameter", g.base_diameter);
  visitor.real("geometry/tip_diameter", g.tip_diameter);
  visitor.real("geometry/tendon_offset_base", g.tendon_offset_base);
  visitor.real("geometry/tendon_offset_tip", g.tendon_offset_tip);
  visitor.reals("geometry/tendon_angles", g.tendon_angle.data(), g.tendon_angle.size());
  auto& m = model.material;
  visitor.real("material/youngs_modulus", m.youngs_modulus);
  visitor.real("material/poisson_ratio", m.poisson_ratio);
  visitor.real("material/density", m.density);
  auto& e = model.environment;
  visitor.real("environment/fluid_density", e.fluid_density);
  visitor.real("environment/gravity", e.gravity);
  visitor.reals("environment/gravity_direction", e.gravity_direction.data(),
                static_cast<std::size_t>(e.gravity_direction.size()));
  visitor.real("tendon_friction", model.tendon_friction);
  visitor.choice("axial_law", model.axial_law, kAxialLawNames);
  visitor.real("max_tension", model.max_tension);
}

// The solver's fields, after the model's; visitor.integer(key, int&) for the counts.
template <typename Options, typename Kind, typename Visitor>
void visitSolverFields(Options& options, Kind& kind, Visitor&& visitor) {
  visitor.choice("solver/method", kind, kSolverKindNames);
  visitor.integer("solver/nodes", options.nodes);
  visitor.real("solver/tolerance", options.tolerance);
  visitor.integer("solver/max_iterations", options.max_iterations);
  visitor.real("solver/min_stretch", options.min_stretch);
}

// Every field of a limb file: the model's, then the solver's.
template <typename Model, typename Options, typename Kind, typename Visitor>
void visitLimbFields(Model& model, Options& options, Kind& kind, Visitor&& visitor) {
  visitLimbModelFields(model, visitor);
  visitSolverFields(options, kind, visitor);
}

}  // namespace kt_cosserat_sim
