#include "closed_loop_corrector.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>

#include <cmath>
#include <stdexcept>

namespace kt_inverse {
namespace inverse_node {
namespace {

const FeedbackOptions& checked(const FeedbackOptions& o) {
  if (!(o.gain > 0.0 && o.gain <= 1.0)) throw std::invalid_argument("feedback gain must be in (0, 1]");
  if (!(o.max_correction > 0.0) || !std::isfinite(o.max_correction)) {
    throw std::invalid_argument("feedback max_correction must be positive and finite (m)");
  }
  if (!(o.min_secant_step >= 0.0) || !std::isfinite(o.min_secant_step)) {
    throw std::invalid_argument("feedback min_secant_step must be non-negative and finite (m)");
  }
  return o;
}

}  // namespace

ClosedLoopCorrector::ClosedLoopCorrector(const FeedbackOptions& options) : options_(checked(options)) {}

Eigen::Vector3d ClosedLoopCorrector::start(const Eigen::Vector3d& goal) {
  if (!goal.allFinite()) throw std::invalid_argument("ClosedLoopCorrector: the goal is not finite");
  goal_ = goal;
  last_.reset();
  return goal;
}

Eigen::Vector3d ClosedLoopCorrector::correct(const Eigen::Vector3d& model_tip, const Eigen::Vector3d& measured_tip) {
  if (!goal_) throw std::logic_error("ClosedLoopCorrector::correct before start");
  if (!model_tip.allFinite() || !measured_tip.allFinite()) {
    throw std::invalid_argument("ClosedLoopCorrector: the model tip or the measured tip is not finite");
  }
  const Sample sample{model_tip, measured_tip};
  if (last_) {
    const double error = (*goal_ - measured_tip).norm();
    const double last_error = (*goal_ - last_->measured_tip).norm();
    if (error > last_error) {
      B_.setIdentity();  // the estimate led away from the goal: start over from the integral step
    } else {
      updateSecant(sample);
    }
  }
  last_ = sample;
  // B is kept invertible by updateSecant (its singular values stay in [kMinGain, kMaxGain]).
  const Eigen::Vector3d step = options_.gain * B_.partialPivLu().solve(*goal_ - measured_tip);
  Eigen::Vector3d shift = model_tip + step - *goal_;
  const double length = shift.norm();
  if (length > options_.max_correction) shift *= options_.max_correction / length;
  return *goal_ + shift;
}

void ClosedLoopCorrector::reset() {
  B_.setIdentity();
  goal_.reset();
  last_.reset();
}

void ClosedLoopCorrector::updateSecant(const Sample& next) {
  const Eigen::Vector3d dp = next.model_tip - last_->model_tip;
  const Eigen::Vector3d dm = next.measured_tip - last_->measured_tip;
  const double dp2 = dp.squaredNorm();
  if (!(std::sqrt(dp2) > options_.min_secant_step)) return;
  const Eigen::Matrix3d candidate = B_ + (dm - B_ * dp) * dp.transpose() / dp2;
  const Eigen::Vector3d sigma = Eigen::JacobiSVD<Eigen::Matrix3d>(candidate).singularValues();  // descending
  // det > 0: a limb whose tip answers a displacement with its mirror image is not a mismatch to correct for.
  if (sigma(0) <= kMaxGain && sigma(2) >= kMinGain && candidate.determinant() > 0.0) B_ = candidate;
}

}  // namespace inverse_node
}  // namespace kt_inverse
