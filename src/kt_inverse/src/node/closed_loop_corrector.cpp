#include "closed_loop_corrector.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace kt_inverse {
namespace inverse_node {
namespace {

const FeedbackOptions& checked(const FeedbackOptions& o, double max_tension) {
  if (!(o.gain > 0.0 && o.gain <= 1.0)) throw std::invalid_argument("feedback gain must be in (0, 1]");
  if (!(o.max_step > 0.0) || !std::isfinite(o.max_step)) {
    throw std::invalid_argument("feedback max_step must be positive and finite (N)");
  }
  if (!(o.min_secant_step >= 0.0) || !std::isfinite(o.min_secant_step)) {
    throw std::invalid_argument("feedback min_secant_step must be non-negative and finite (N)");
  }
  if (!(max_tension > 0.0) || !std::isfinite(max_tension)) {
    throw std::invalid_argument("max_tension must be positive and finite (N)");
  }
  return o;
}

Eigen::Vector2d singularValues(const TipJacobian& J) { return Eigen::JacobiSVD<TipJacobian>(J).singularValues(); }

}  // namespace

ClosedLoopCorrector::ClosedLoopCorrector(const FeedbackOptions& options, double max_tension)
    : options_(checked(options, max_tension)), max_tension_(max_tension) {}

void ClosedLoopCorrector::start(const Eigen::Vector3d& goal, const Eigen::Vector4d& command,
                                const TipJacobian& model_jacobian, const Eigen::Vector2d& co_contraction) {
  if (!goal.allFinite()) throw std::invalid_argument("ClosedLoopCorrector: the goal is not finite");
  if (!command.allFinite() || (command.array() < 0.0).any() || (command.array() > max_tension_).any()) {
    throw std::invalid_argument("ClosedLoopCorrector: the command is not within [0, max_tension]");
  }
  if (!co_contraction.allFinite() || (co_contraction.array() < 0.0).any() ||
      (co_contraction.array() > max_tension_).any()) {
    throw std::invalid_argument("ClosedLoopCorrector: the co-contraction is not within [0, max_tension]");
  }
  const Eigen::Vector2d sigma = model_jacobian.allFinite() ? singularValues(model_jacobian) : Eigen::Vector2d::Zero();
  if (!(sigma(1) > 1e-9 * sigma(0))) {
    throw std::invalid_argument("ClosedLoopCorrector: the model's tip Jacobian is not finite or has rank below 2");
  }
  State s;
  s.goal = goal;
  s.model_jacobian = model_jacobian;
  s.co_contraction = co_contraction;
  s.difference = Eigen::Vector2d(command(0) - command(2), command(1) - command(3));
  s.radius = options_.max_step;
  state_ = s;
  jacobian_ = model_jacobian;
}

Eigen::Vector4d ClosedLoopCorrector::correct(const Eigen::Vector3d& measured_tip) {
  if (!state_) throw std::logic_error("ClosedLoopCorrector::correct before start");
  if (!measured_tip.allFinite()) throw std::invalid_argument("ClosedLoopCorrector: the measured tip is not finite");
  State& s = *state_;
  // Any two measured commands are a secant of the limb's response, a failed step's included.
  if (s.last_tip) updateSecant(s.difference - s.last_difference, measured_tip - *s.last_tip);
  s.last_tip = measured_tip;
  s.last_difference = s.difference;
  const double error = (s.goal - measured_tip).norm();
  if (!s.best || error <= s.best->error) {
    if (s.best) s.radius = std::min(2.0 * s.radius, options_.max_step);
    s.best = Best{s.difference, measured_tip, error};
  } else {
    s.radius *= 0.25;  // the step made things worse: a shorter one from the best command so far
  }
  const Eigen::Vector2d step = trustRegionStep(s.goal - s.best->tip, s.radius);
  Eigen::Vector2d next = s.best->difference + step;
  for (int pair = 0; pair < 2; ++pair) {
    const double reach = max_tension_ - s.co_contraction(pair);  // the box bounds a pair's difference
    next(pair) = std::clamp(next(pair), -reach, reach);
  }
  s.difference = next;
  return tensions(next);
}

Eigen::Vector2d ClosedLoopCorrector::trustRegionStep(const Eigen::Vector3d& error, double radius) const {
  // Least squares: the error's component normal to the limb's tip surface cannot be corrected and is ignored.
  const Eigen::Matrix2d JtJ = jacobian_.transpose() * jacobian_;
  const Eigen::Vector2d Jte = jacobian_.transpose() * error;
  const Eigen::Vector2d gauss_newton = options_.gain * jacobian_.colPivHouseholderQr().solve(error);
  if (gauss_newton.norm() <= radius) return gauss_newton;
  // The minimiser of |J s - e| on the sphere |s| = radius: s(lambda) = gain (J^T J + lambda I)^{-1} J^T e, whose
  // length falls monotonically with lambda (More 1978); bisection on log(lambda). Unlike a shortened Gauss-Newton
  // step it turns away from J's weak direction, where the linear prediction is least trustworthy.
  auto step = [&](double lambda) -> Eigen::Vector2d {
    return options_.gain * (JtJ + lambda * Eigen::Matrix2d::Identity()).ldlt().solve(Jte);
  };
  double lo = 1e-12 * JtJ.trace(), hi = 1e12 * JtJ.trace();
  for (int i = 0; i < 60; ++i) {
    const double mid = std::sqrt(lo * hi);
    (step(mid).norm() > radius ? lo : hi) = mid;
  }
  return step(hi);
}

Eigen::Vector4d ClosedLoopCorrector::tensions(const Eigen::Vector2d& difference) const {
  const Eigen::Vector2d& c = state_->co_contraction;
  Eigen::Vector4d T;
  for (int pair = 0; pair < 2; ++pair) {
    T(pair) = c(pair) + std::max(difference(pair), 0.0);
    T(pair + 2) = c(pair) + std::max(-difference(pair), 0.0);
  }
  return T.cwiseMax(0.0).cwiseMin(max_tension_);
}

void ClosedLoopCorrector::updateSecant(const Eigen::Vector2d& dd, const Eigen::Vector3d& dm) {
  if (!(dd.cwiseAbs().maxCoeff() > options_.min_secant_step)) return;
  const TipJacobian candidate = jacobian_ + (dm - jacobian_ * dd) * dd.transpose() / dd.squaredNorm();
  const Eigen::Vector2d sigma = singularValues(candidate);  // descending
  const Eigen::Vector2d model = singularValues(state_->model_jacobian);
  if (sigma(0) <= kMaxGain * model(0) && sigma(1) >= kMinGain * model(1)) jacobian_ = candidate;
}

}  // namespace inverse_node
}  // namespace kt_inverse
