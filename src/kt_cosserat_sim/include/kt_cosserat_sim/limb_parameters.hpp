// Parameters of the tapered, four-tendon silicone limb (paper, section III-B) and of the solver.
// All quantities in SI units (REP-103): metres, newtons, pascals, kilograms per cubic metre, radians.
#pragma once

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>

namespace kt_cosserat_sim {

constexpr int kTendonCount = 4;

// Tension T_i of each tendon, newtons; index i-1 holds tendon i.
using Tensions = Eigen::Matrix<double, kTendonCount, 1>;

struct LimbGeometry {
  double length = 0.6;                 // L, nominal (reference) length
  double base_diameter = 0.060;        // cross-section diameter at s = 0
  double tip_diameter = 0.020;         // cross-section diameter at s = L
  double tendon_offset_base = 0.020;   // |r_i(0)|, radial tendon offset at the base
  double tendon_offset_tip = 0.00325;  // |r_i(L)|, radial tendon offset at the tip disc
  // Angle of tendon i about the rod axis, measured from body axis d1 (which is +y of limb_base at rest).
  std::array<double, kTendonCount> tendon_angle = {0.0, 0.5 * 3.14159265358979323846, 3.14159265358979323846,
                                                   1.5 * 3.14159265358979323846};
};

struct LimbMaterial {
  double youngs_modulus = 70e3;  // E
  double poisson_ratio = 0.5;    // nu; G = E / (2 (1 + nu))
  double density = 1070.0;       // rho
  double shearModulus() const { return youngs_modulus / (2.0 * (1.0 + poisson_ratio)); }
};

// The surrounding medium and gravity. The net distributed weight is (rho - rho_fluid) g A(s) along gravity_direction.
struct Environment {
  double fluid_density = 1000.0;                                 // rho_fluid, fresh water
  double gravity = 9.81;                                         // g; 0 switches gravity off
  Eigen::Vector3d gravity_direction = Eigen::Vector3d::UnitX();  // in limb_base; the limb hangs along +x
  bool hasGravity() const { return gravity != 0.0; }
  // gravity_direction as a unit vector, scaled by its largest |component| before the norm is taken: the plain norm
  // of (1e300, 0, 0) overflows to infinity and that of (1e-300, 0, 0) underflows to 0, the direction of both is +x.
  Eigen::Vector3d gravityUnit() const { return gravity_direction.stableNormalized(); }
};

// Axial law of the backbone: inextensible Kirchhoff rod (epsilon_3 = 0, the paper's default) or the linear law
// E A epsilon_3 = n_3 (paper eq. 5, whose text writes rho A by mistake).
enum class AxialLaw { kInextensible, kExtensible };

struct LimbModel {
  LimbGeometry geometry;
  LimbMaterial material;
  Environment environment;
  AxialLaw axial_law = AxialLaw::kInextensible;
  double max_tension = 10.0;  // upper bound of a valid tendon tension, newtons
  // mu, the capstan friction coefficient of the tendons in their sheaths (tendon_friction.hpp), in [0, 1];
  // 0, the default, is the paper's frictionless tendons.
  double tendon_friction = 0.0;
};

// Backbone node counts. kMaxSolverNodes bounds the grid (2 (nodes - 1) + 1 sections): a larger count cannot improve
// the answer, INT_MAX overflowed the section count, and a solver holds about 5 KB a node (kt_forward with the
// extensible law and friction peaked at 51 MiB at 1e4 nodes, 466 MiB at 1e5; kt_dataset, a solver per thread, at
// 104 MiB with its 2 threads at 1e4). 1e4 nodes take about 0.15 s a solve. kMinAccurateNodes is the smallest count
// whose tip stays within 0.05 mm of the converged one (800 nodes) over 26 configurations in [0, 10] N, measured with
// kt_forward: 0.048 mm at 22 nodes in water (the default), 0.073 mm at 20, 2.1 mm at 10, 278 mm at 2; in air (fluid
// density 0) the same bound needs 27 nodes (0.052 mm at 26, 0.039 mm at 28).
constexpr int kMaxSolverNodes = 10000;
constexpr int kMinAccurateNodes = 22;

// Bounds of the solver options, so that every solve ends in bounded time (measured with kt_forward's solver on this
// project's 2-core VM). A tolerance below the residual that double precision reaches is never met and the solve
// runs all its iterations: the two-stage residual levels off near 1e-15 N m at the shipped 10 N and near 8e-14 N m at
// 1000 N, the shooting solver's near 1e-14 N m, so kMinSolverTolerance is reached by both. Above kMaxSolverTolerance
// the gravity iteration would stop before it has begun (the limb's moments are about 0.1 N m). kMaxSolverIterations
// bounds a solve that does not converge: the slowest converging solve measured took 101 iterations (friction 1 at
// 1000 N), an iteration about 10 us at 25 nodes and 20 ms (40 ms with friction) at kMaxSolverNodes. The shooting
// solver's iteration limits are fixed, its cost grows with the nodes: at kMaxShootingNodes a solve that fails takes
// about 2 minutes (1.5 s at 25 nodes).
constexpr double kMinSolverTolerance = 1e-12;  // N m
constexpr double kMaxSolverTolerance = 1e-3;   // N m
constexpr int kMaxSolverIterations = 1000;
constexpr int kMaxShootingNodes = 1000;

struct SolverOptions {
  int nodes = 25;            // backbone nodes from base to tip, both included (tip within 0.05 mm of 4x finer)
  double tolerance = 1e-9;   // equilibrium residual (N m) at which the gravity iteration stops (tip to ~5e-9 m)
  int max_iterations = 200;  // outer (gravity) iterations of the two-stage scheme
  // Smallest admissible stretch 1 + epsilon_3 of the extensible law; below it the linear law is out of its range.
  double min_stretch = 0.1;
};

// Describes the first problem found, or nothing when the parameters are usable.
std::optional<std::string> validate(const LimbModel& model);
std::optional<std::string> validate(const SolverOptions& options);
// Non-finite, negative or above-maximum tensions are rejected with the tendon named in the message.
std::optional<std::string> validateTensions(const Tensions& tensions, double max_tension);

}  // namespace kt_cosserat_sim
