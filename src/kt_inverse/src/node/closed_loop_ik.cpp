#include "closed_loop_ik.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace kt_inverse {
namespace inverse_node {
namespace {

std::unique_ptr<TensionPredictor> checked(std::unique_ptr<TensionPredictor> guess) {
  if (!guess) throw std::invalid_argument("ClosedLoopIk needs a learned model for its warm start");
  return guess;
}

}  // namespace

ClosedLoopIk::ClosedLoopIk(std::unique_ptr<TensionPredictor> guess, const kt_cosserat_sim::LimbModel& model,
                           const kt_cosserat_sim::SolverOptions& solver, const RefinerOptions& refiner,
                           const FeedbackOptions& feedback)
    : guess_(checked(std::move(guess))),
      refiner_(model, solver, refiner),
      corrector_(feedback, refiner_.maxTension()) {}

void ClosedLoopIk::reset() {
  guess_->reset();
  corrector_.reset();
  last_.reset();
  friction_ = kt_cosserat_sim::FrictionState{};
}

Eigen::Vector4d ClosedLoopIk::predict(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) {
  if (!r.allFinite() || !T.allFinite() || !r_d.allFinite()) {
    throw std::invalid_argument("ClosedLoopIk: the measured state or the goal is not finite");
  }
  last_ = last_ && last_->goal == r_d ? correction(r) : first(r, T, r_d);
  return last_->tensions;
}

IkStep ClosedLoopIk::first(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) {
  const double max_tension = refiner_.maxTension();
  const Eigen::Vector4d guess = clampTensions(guess_->predict(r, T, r_d), max_tension);
  const Eigen::Vector4d previous = last_ ? last_->tensions : clampTensions(T, max_tension);
  const RefineResult refined = refiner_.refine(r_d, guess, previous, friction_);
  if (refined.status == RefineStatus::kSolverFailed) {
    throw std::runtime_error("the IK model could not be solved: " + refined.message);
  }
  friction_ = refined.friction_state;
  IkStep step;
  step.goal = r_d;
  step.tensions = refined.tensions;
  step.model_tip = refined.tip;
  step.status = refined.status;
  step.reachable = refined.reachable;
  step.nearest_distance = refined.distance;
  return step;
}

IkStep ClosedLoopIk::correction(const Eigen::Vector3d& r) {
  IkStep step = *last_;
  if (step.corrections == 0) {
    // The corrector starts at the goal's first correction, not with its first command: the Jacobian's two forward
    // solves stay off the goal -> command latency path, and a goal reached at once never needs them.
    corrector_.start(step.goal, step.tensions, modelJacobian(step.tensions, step.model_tip),
                     coContraction(step.tensions));
  }
  step.tensions = corrector_.correct(r);
  kt_cosserat_sim::FrictionState after;
  const std::optional<Eigen::Vector3d> tip = refiner_.tip(step.tensions, friction_, &after);
  if (!tip) throw std::runtime_error("the IK model could not be solved for the corrected command");
  friction_ = after;
  step.model_tip = *tip;
  const double distance = (*tip - step.goal).norm();
  step.nearest_distance = std::min(step.nearest_distance, distance);
  step.reachable = step.reachable || distance <= refiner_.options().reach_tolerance;
  ++step.corrections;
  return step;
}

TipJacobian ClosedLoopIk::modelJacobian(const Eigen::Vector4d& at, const Eigen::Vector3d& tip) {
  TipJacobian J;
  for (int pair = 0; pair < 2; ++pair) {
    // The pair's taut tendon (a co-contraction barely moves the tip, so dT_i ~ d(T_i - T_{i+2})), inwards from a
    // bound of the box.
    const int tendon = at(pair) >= at(pair + 2) ? pair : pair + 2;
    const double sign = tendon == pair ? 1.0 : -1.0;  // d(T_i - T_{i+2}) / dT_tendon
    const double step = at(tendon) + kJacobianStep <= refiner_.maxTension() ? kJacobianStep : -kJacobianStep;
    Eigen::Vector4d T = at;
    T(tendon) += step;
    // From the state the command left (friction_, whose base tensions are `at`): with friction, the response to
    // pulling the tendon on (one-sided: releasing it first only slides it near the base, tip_refiner.cpp).
    const std::optional<Eigen::Vector3d> moved = refiner_.tip(T, friction_);
    if (!moved) throw std::runtime_error("the IK model could not be solved for its tip Jacobian");
    J.col(pair) = sign * (*moved - tip) / step;
  }
  return J;
}

Eigen::Vector2d ClosedLoopIk::coContraction(const Eigen::Vector4d& T) const {
  const RefinerOptions& o = refiner_.options();
  switch (o.redundancy) {
    case Redundancy::kMinTension: return Eigen::Vector2d::Zero();
    case Redundancy::kPretension: return Eigen::Vector2d::Constant(std::min(o.pretension, refiner_.maxTension()));
    case Redundancy::kMinChange: break;
  }
  return Eigen::Vector2d(std::min(T(0), T(2)), std::min(T(1), T(3)));
}

}  // namespace inverse_node
}  // namespace kt_inverse
