// The steady-state shape of the limb for one set of tendon tensions, as produced by the solvers.
#pragma once

#include "kt_cosserat_sim/limb_parameters.hpp"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace kt_cosserat_sim {

enum class SolveStatus {
  kConverged,
  kNotConverged,          // iteration limit reached; residual says how far from equilibrium
  kInvalidInput,          // tensions or parameters rejected before solving
  kExtensibleLawInvalid,  // the linear axial law would need 1 + epsilon_3 below SolverOptions::min_stretch
};

const char* toString(SolveStatus status);

// Quantities at backbone node k (s_k = k L / (nodes - 1)). Vectors named as in the paper and in Rucker & Webster:
// p position, R orientation (columns d1 d2 d3), u curvature in the section frame, n and m the internal force and moment
// of the rod material in limb_base, p_i the tendon paths p + R r_i.
struct RodSolution {
  SolveStatus status = SolveStatus::kInvalidInput;
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;  // largest moment imbalance of a cut, N m
  std::string message;    // why the solve failed; empty when converged

  Tensions tensions = Tensions::Zero();
  std::vector<double> s;
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Matrix3d> R;
  std::vector<Eigen::Vector3d> u;
  std::vector<double> stretch;  // 1 + epsilon_3
  std::vector<Eigen::Vector3d> n;
  std::vector<Eigen::Vector3d> m;
  std::array<std::vector<Eigen::Vector3d>, kTendonCount> tendon_paths;
  // T_i(s) along each tendon: `tensions` at every node without friction, the capstan law with it
  // (tendon_friction.hpp).
  std::vector<Tensions> tendon_tension;

  const Eigen::Vector3d& tipPosition() const { return p.back(); }
  const Eigen::Matrix3d& tipOrientation() const { return R.back(); }
  std::size_t nodeCount() const { return p.size(); }
};

}  // namespace kt_cosserat_sim
