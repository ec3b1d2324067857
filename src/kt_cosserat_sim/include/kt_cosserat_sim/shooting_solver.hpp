// Second, independent solution path: the boundary-value problem of Rucker & Webster 2011 solved by shooting.
//
// The state (p, R, n, u) is integrated base to tip with classical Runge-Kutta. The tendons load the rod through the
// distributed force f_i = -T_i p_i' x (p_i' x p_i'') / |p_i'|^3 = T_i d/ds(t_i) applied at p_i, which makes u' the
// solution of a 3x3 linear system (R&W eq. 15 specialised to the Kirchhoff rod, v = e3):
//   (K + sum_i T_i [r_i]x B_i) u' = -u x K u - K' u - e3 x R^T n - sum_i T_i [r_i]x a_i,
//   n' = -w g - R sum_i T_i (a_i + B_i u')                        (eq. 2),
// with q_i = e3 + u x r_i + r_i', t_i = q_i/|q_i|, P_i = (I - t_i t_i^T)/|q_i|, a_i = u x t_i + P_i (u x r_i'),
// B_i = -P_i [r_i]x. The tip boundary conditions are the point force and moment of the tendon terminations:
//   n(L) = -sum_i T_i R t_i(L),   K u(L) = -sum_i T_i r_i x t_i(L).
// Newton's method on the six unknowns n(0), u(0) enforces them. Inextensible law and frictionless tendons only: the
// capstan tension T_i(s) would make the T_i' t_i term of f_i depend on |t_i'|, nonlinear in u' (tendon_friction.hpp).
#pragma once

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/tapered_rod.hpp"

#include <Eigen/Core>

namespace kt_cosserat_sim {

class ShootingSolver final : public ForwardSolver {
 public:
  ShootingSolver(const LimbModel& model, const SolverOptions& options, int steps_per_interval = 16);

  void resetWarmStart() override { has_warm_ = false; }

 protected:
  RodSolution solveValid(const Tensions& tensions, const FrictionState& previous, FrictionState& next) override;
  void applyTolerance(double tolerance) override { options_.tolerance = tolerance; }

 private:
  using Unknowns = Eigen::Matrix<double, 6, 1>;
  struct Trajectory;

  // Integrates from the base with the given n(0), u(0); returns the tip residual, fills `trajectory` when given.
  Unknowns shoot(const Tensions& tensions, const Unknowns& x, Trajectory* trajectory) const;
  Unknowns initialGuess(const Tensions& tensions) const;
  // Damped Newton's method with a finite-difference Jacobian on the tip residual; updates x.
  bool newton(const Tensions& tensions, Unknowns& x, int& iterations, double& residual) const;

  TaperedRod rod_;
  SolverOptions options_;
  int steps_per_interval_;
  bool has_warm_ = false;
  Unknowns warm_;
};

}  // namespace kt_cosserat_sim
