#include "kt_cosserat_sim/shooting_solver.hpp"

#include "kt_cosserat_sim/base_frame.hpp"
#include "kt_cosserat_sim/lie_group.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace kt_cosserat_sim {
namespace {

constexpr int kMaxNewtonIterations = 25;  // Newton converges in 4-6 from a good start
constexpr double kMomentScale = 10.0;     // 1/m: weighs moment residuals (N m) against force residuals (N)

struct RodState {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  Eigen::Vector3d n;
  Eigen::Vector3d u;

  RodState operator+(const RodState& o) const { return {p + o.p, R + o.R, n + o.n, u + o.u}; }
  RodState operator*(double k) const { return {k * p, k * R, k * n, k * u}; }
};

}  // namespace

struct ShootingSolver::Trajectory {
  std::vector<RodState> nodes;
};

namespace {

RodState derivative(const TaperedRod& rod, double s, const RodState& y, const Tensions& tensions) {
  const CrossSection c = rod.section(s);
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d n_b = y.R.transpose() * y.n;
  Eigen::Matrix3d A = c.K.asDiagonal();
  Eigen::Vector3d rhs = -y.u.cross(c.K.cwiseProduct(y.u)) - c.dK_ds.cwiseProduct(y.u) - e3.cross(n_b);
  Eigen::Vector3d a[kTendonCount];
  Eigen::Matrix3d B[kTendonCount];
  for (int i = 0; i < kTendonCount; ++i) {
    const Eigen::Vector3d q = e3 + y.u.cross(c.r[i]) + c.dr_ds[i];
    const double q_norm = q.norm();
    const Eigen::Vector3d t = q / q_norm;
    const Eigen::Matrix3d P = (Eigen::Matrix3d::Identity() - t * t.transpose()) / q_norm;
    const Eigen::Matrix3d r_hat = skew(c.r[i]);
    a[i] = y.u.cross(t) + P * y.u.cross(c.dr_ds[i]);
    B[i] = -P * r_hat;
    A += tensions(i) * r_hat * B[i];
    rhs -= tensions(i) * r_hat * a[i];
  }
  RodState dy;
  dy.u = A.partialPivLu().solve(rhs);
  Eigen::Vector3d f_tendons_b = Eigen::Vector3d::Zero();
  for (int i = 0; i < kTendonCount; ++i) f_tendons_b += tensions(i) * (a[i] + B[i] * dy.u);
  dy.p = y.R.col(2);
  dy.R = y.R * skew(y.u);
  dy.n = -c.weight * rod.gravityDirection() - y.R * f_tendons_b;
  return dy;
}

}  // namespace

ShootingSolver::ShootingSolver(const LimbModel& model, const SolverOptions& options, int steps_per_interval)
    : ForwardSolver(model.max_tension, 0), rod_(model), options_(options), steps_per_interval_(steps_per_interval) {
  if (auto problem = validate(model)) throw std::invalid_argument(*problem);
  if (auto problem = validate(options)) throw std::invalid_argument(*problem);
  if (model.tendon_friction != 0.0) {
    throw std::invalid_argument("the shooting solver implements frictionless tendons only (tendon_friction 0)");
  }
  if (model.axial_law != AxialLaw::kInextensible) {
    throw std::invalid_argument("the shooting solver implements the inextensible law only");
  }
  if (steps_per_interval < 1) throw std::invalid_argument("steps_per_interval must be at least 1");
  if (options.nodes > kMaxShootingNodes) {
    throw std::invalid_argument("the shooting solver takes at most " + std::to_string(kMaxShootingNodes) +
                                " nodes (nodes = " + std::to_string(options.nodes) + ")");
  }
}

ShootingSolver::Unknowns ShootingSolver::initialGuess(const Tensions& tensions) const {
  // Straight rod: tendons parallel to the axis, each contributing the moment T_i r_i x e3 at the base.
  const CrossSection c = rod_.section(0.0);
  const Eigen::Matrix3d R0 = baseOrientation();
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (int i = 0; i < kTendonCount; ++i) moment -= tensions(i) * c.r[i].cross(Eigen::Vector3d::UnitZ());
  Unknowns x;
  x.head<3>() = rod_.weightBeyond(0.0) * rod_.gravityDirection() - tensions.sum() * R0.col(2);
  x.tail<3>() = moment.cwiseQuotient(c.K);
  return x;
}

ShootingSolver::Unknowns ShootingSolver::shoot(const Tensions& tensions, const Unknowns& x,
                                               Trajectory* trajectory) const {
  RodState y{Eigen::Vector3d::Zero(), baseOrientation(), x.head<3>(), x.tail<3>()};
  const int intervals = options_.nodes - 1;
  const double h = rod_.length() / (intervals * steps_per_interval_);
  if (trajectory) {
    trajectory->nodes.clear();
    trajectory->nodes.push_back(y);
  }
  for (int k = 0; k < intervals; ++k) {
    for (int step = 0; step < steps_per_interval_; ++step) {
      const double s = (k * steps_per_interval_ + step) * h;
      const RodState k1 = derivative(rod_, s, y, tensions);
      const RodState k2 = derivative(rod_, s + 0.5 * h, y + k1 * (0.5 * h), tensions);
      const RodState k3 = derivative(rod_, s + 0.5 * h, y + k2 * (0.5 * h), tensions);
      const RodState k4 = derivative(rod_, s + h, y + k3 * h, tensions);
      y = y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    if (trajectory) trajectory->nodes.push_back(y);
  }
  const CrossSection tip = rod_.section(rod_.length());
  Unknowns residual;
  residual.head<3>() = y.n;
  residual.tail<3>() = tip.K.cwiseProduct(y.u);
  for (int i = 0; i < kTendonCount; ++i) {
    const Eigen::Vector3d t = (Eigen::Vector3d::UnitZ() + y.u.cross(tip.r[i]) + tip.dr_ds[i]).normalized();
    residual.head<3>() += tensions(i) * y.R * t;
    residual.tail<3>() += tensions(i) * tip.r[i].cross(t);
  }
  residual.tail<3>() *= kMomentScale;
  return residual;
}

bool ShootingSolver::newton(const Tensions& tensions, Unknowns& x, int& iterations, double& residual) const {
  Unknowns r = shoot(tensions, x, nullptr);
  for (iterations = 1; iterations <= kMaxNewtonIterations && r.allFinite(); ++iterations) {
    if (r.norm() < options_.tolerance) {
      residual = r.norm();
      return true;
    }
    Eigen::Matrix<double, 6, 6> J;
    for (int k = 0; k < 6; ++k) {
      const double step = 1e-7 * std::max(1.0, std::abs(x(k)));
      Unknowns xk = x;
      xk(k) += step;
      J.col(k) = (shoot(tensions, xk, nullptr) - r) / step;
    }
    const Unknowns dx = -J.fullPivLu().solve(r);
    double scale = 1.0;
    Unknowns x_trial, r_trial;
    for (int halving = 0; halving < 20; ++halving, scale *= 0.5) {
      x_trial = x + scale * dx;
      r_trial = shoot(tensions, x_trial, nullptr);
      if (r_trial.allFinite() && r_trial.norm() < r.norm()) break;
    }
    x = x_trial;
    r = r_trial;
  }
  residual = r.norm();
  return false;
}

RodSolution ShootingSolver::solveValid(const Tensions& tensions, const FrictionState& /*previous*/,
                                       FrictionState& /*next*/) {
  RodSolution solution;
  solution.tensions = tensions;
  // After a large change of the tensions the previous base state can lie outside Newton's basin: fall back to the
  // straight-rod guess before the continuation below.
  Unknowns x = has_warm_ ? warm_ : initialGuess(tensions);
  double residual = 0.0;
  bool converged = newton(tensions, x, solution.iterations, residual);
  if (!converged && has_warm_) {
    int iterations = 0;
    x = initialGuess(tensions);
    converged = newton(tensions, x, iterations, residual);
    solution.iterations += iterations;
  }
  // Strongly curled shapes can lie outside Newton's basin from the guess: continue from the rest shape along the
  // tension ray, each stage warm-starting the next.
  for (int stages = 4; !converged && stages <= 16; stages *= 2) {
    x = initialGuess(Tensions::Zero());
    converged = true;
    for (int stage = 1; stage <= stages && converged; ++stage) {
      int iterations = 0;
      converged = newton(tensions * (static_cast<double>(stage) / stages), x, iterations, residual);
      solution.iterations += iterations;
    }
  }
  solution.residual = residual;
  if (!converged) {
    solution.status = SolveStatus::kNotConverged;
    std::ostringstream out;
    out << "shooting did not converge (residual " << residual << ")";
    solution.message = out.str();
    return solution;
  }
  solution.status = SolveStatus::kConverged;
  Trajectory trajectory;
  shoot(tensions, x, &trajectory);
  solution.converged = true;
  const double h = rod_.length() / (options_.nodes - 1);
  for (std::size_t k = 0; k < trajectory.nodes.size(); ++k) {
    const RodState& y = trajectory.nodes[k];
    const CrossSection c = rod_.section(k * h);
    solution.s.push_back(c.s);
    solution.p.push_back(y.p);
    solution.R.push_back(y.R);
    solution.u.push_back(y.u);
    solution.stretch.push_back(1.0);
    solution.n.push_back(y.n);
    solution.m.push_back(y.R * c.K.cwiseProduct(y.u));
    for (int i = 0; i < kTendonCount; ++i) solution.tendon_paths[i].push_back(y.p + y.R * c.r[i]);
    solution.tendon_tension.push_back(tensions);
  }
  has_warm_ = true;
  warm_ = x;
  return solution;
}

}  // namespace kt_cosserat_sim
