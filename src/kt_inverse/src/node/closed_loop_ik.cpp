#include "closed_loop_ik.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>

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

int checkedCommands(int max_commands) {
  if (max_commands < 1) throw std::invalid_argument("ClosedLoopIk: max_commands must be at least 1");
  return max_commands;
}

}  // namespace

ClosedLoopIk::ClosedLoopIk(std::unique_ptr<TensionPredictor> guess, const kt_cosserat_sim::LimbModel& model,
                           const kt_cosserat_sim::SolverOptions& solver, const RefinerOptions& refiner,
                           const FeedbackOptions& feedback, const ManeuverOptions& maneuvers, int max_commands,
                           const AdaptationOptions& adaptation)
    : guess_(checked(std::move(guess))),
      model_(model),
      configured_model_(model),
      solver_(solver),
      refiner_options_(refiner),
      maneuver_options_(maneuvers),
      planner_(model, solver, refiner, maneuvers),
      adaptation_(model, solver, adaptation),
      corrector_(feedback, planner_.refiner().maxTension()),
      friction_on_(model.tendon_friction > 0.0),
      max_commands_(checkedCommands(max_commands)) {}

void ClosedLoopIk::reset() {
  guess_->reset();
  corrector_.reset();
  pending_.clear();
  last_.reset();
  friction_ = kt_cosserat_sim::FrictionState{};
  adaptation_.reset();
  if (adapted_) {
    adapted_ = false;
    model_ = configured_model_;
    planner_ = ManeuverPlanner(model_, solver_, refiner_options_, maneuver_options_);
    if (!experience_.empty()) planner_.learn(experience_);  // the configured model's, accepted before
  }
}

std::optional<std::string> ClosedLoopIk::setExperience(const std::vector<SolvedManeuver>& maneuvers) {
  ManeuverPlanner planner(model_, solver_, refiner_options_, maneuver_options_);
  if (auto problem = planner.learn(maneuvers)) return problem;
  planner_ = std::move(planner);
  if (!adapted_) experience_ = maneuvers;
  return std::nullopt;
}

void ClosedLoopIk::setRedundancy(Redundancy redundancy, double pretension) {
  planner_.setRedundancy(redundancy, pretension);
  refiner_options_.redundancy = redundancy;
  refiner_options_.pretension = pretension;
}

Eigen::Vector4d ClosedLoopIk::predict(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) {
  if (!r.allFinite() || !T.allFinite() || !r_d.allFinite()) {
    throw std::invalid_argument("ClosedLoopIk: the measured state or the goal is not finite");
  }
  if (last_ && last_->goal == r_d) {
    if (friction_on_) adaptation_.measured(r);  // r answers the last command (the executor waits for it)
    IkStep next = !pending_.empty() ? sendPending(*last_) : friction_on_ ? frictionCorrection(r) : correction(r);
    ++next.corrections;
    last_ = next;
  } else {
    last_ = first(r, T, r_d);
  }
  return last_->tensions;
}

IkStep ClosedLoopIk::first(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) {
  const double max_tension = refiner().maxTension();
  const Eigen::Vector4d guess = clampTensions(guess_->predict(r, T, r_d), max_tension);
  const Eigen::Vector4d previous = last_ ? last_->tensions : clampTensions(T, max_tension);
  pending_.clear();
  secant_ = Eigen::Matrix3d::Identity();
  secant_model_.reset();
  const RefineResult refined = planner_.plan(r_d, guess, previous, friction_);
  if (refined.status == RefineStatus::kSolverFailed) {
    throw std::runtime_error("the IK model could not be solved: " + refined.message);
  }
  IkStep step;
  step.goal = r_d;
  step.status = refined.status;
  step.reachable = refined.reachable;
  step.nearest_distance = refined.distance;
  if (!friction_on_) {
    friction_ = refined.friction_state;
    step.tensions = refined.tensions;
    step.model_tip = refined.tip;
    return step;
  }
  step.maneuvers = refined.maneuver() ? 1 : 0;
  queue(refined);
  return sendPending(step);
}

void ClosedLoopIk::queue(const RefineResult& plan) {
  pending_.assign(plan.approach.begin(), plan.approach.end());
  pending_.push_back(plan.tensions);
}

IkStep ClosedLoopIk::sendPending(IkStep step) {
  const Eigen::Vector4d T = pending_.front();
  kt_cosserat_sim::FrictionState after;
  const std::optional<Eigen::Vector3d> tip = refiner().tip(T, friction_, &after);
  if (!tip) throw std::runtime_error("the IK model could not be solved for a command of the plan");
  // Only now: a throw above leaves the plan, the state and the goal as they were.
  pending_.pop_front();
  friction_ = after;
  adaptation_.commanded(T);
  step.tensions = T;
  step.model_tip = *tip;
  step.pending = static_cast<int>(pending_.size());
  if (pending_.empty()) step.nearest_distance = std::min(step.nearest_distance, (*tip - step.goal).norm());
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
  const std::optional<Eigen::Vector3d> tip = refiner().tip(step.tensions, friction_, &after);
  if (!tip) throw std::runtime_error("the IK model could not be solved for the corrected command");
  friction_ = after;
  step.model_tip = *tip;
  const double distance = (*tip - step.goal).norm();
  step.nearest_distance = std::min(step.nearest_distance, distance);
  step.reachable = step.reachable || withinReach(refiner().options(), distance);
  return step;
}

TipJacobian ClosedLoopIk::modelJacobian(const Eigen::Vector4d& at, const Eigen::Vector3d& tip) {
  TipJacobian J;
  for (int pair = 0; pair < 2; ++pair) {
    // The pair's taut tendon (a co-contraction barely moves the tip, so dT_i ~ d(T_i - T_{i+2})), inwards from a
    // bound of the box.
    const int tendon = at(pair) >= at(pair + 2) ? pair : pair + 2;
    const double sign = tendon == pair ? 1.0 : -1.0;  // d(T_i - T_{i+2}) / dT_tendon
    const double step = at(tendon) + kJacobianStep <= refiner().maxTension() ? kJacobianStep : -kJacobianStep;
    Eigen::Vector4d T = at;
    T(tendon) += step;
    // From the state the command left (friction_, whose base tensions are `at`): with friction, the response to
    // pulling the tendon on (one-sided: releasing it first only slides it near the base, tip_refiner.cpp).
    const std::optional<Eigen::Vector3d> moved = refiner().tip(T, friction_);
    if (!moved) throw std::runtime_error("the IK model could not be solved for its tip Jacobian");
    J.col(pair) = sign * (*moved - tip) / step;
  }
  return J;
}

void ClosedLoopIk::adapt(IkStep& step) {
  const std::optional<Refit> refit = adaptation_.refit(model_);
  if (!refit) return;
  ManeuverPlanner planner(refit->model, solver_, refiner_options_, maneuver_options_);
  // The friction state of the commands so far on the refitted model: a replay from rest of the record.
  kt_cosserat_sim::FrictionState state;
  std::optional<Eigen::Vector3d> tip;
  for (const Eigen::Vector4d& T : adaptation_.commands()) {
    kt_cosserat_sim::FrictionState after;
    tip = planner.refiner().tip(T, state, &after);
    if (!tip) return;  // the refit does not solve the record: keep the model in use
    state = after;
  }
  if (!tip) return;
  model_ = refit->model;
  adapted_ = true;
  planner_ = std::move(planner);
  friction_ = state;
  step.model_tip = *tip;
  secant_ = Eigen::Matrix3d::Identity();
  secant_model_.reset();
}

IkStep ClosedLoopIk::frictionCorrection(const Eigen::Vector3d& r) {
  IkStep step = *last_;
  adapt(step);
  const double error = (step.goal - r).norm();
  if (secant_model_) {
    // Broyden's update of B ~ d(measured tip) / d(model tip) from the last two commands (B = I: the measured offset).
    const Eigen::Vector3d dt = step.model_tip - *secant_model_, dm = r - secant_measured_;
    if (dt.norm() > kMinSecantMove) {
      const Eigen::Matrix3d B = secant_ + (dm - secant_ * dt) * dt.transpose() / dt.squaredNorm();
      const Eigen::Vector3d sigma = Eigen::JacobiSVD<Eigen::Matrix3d>(B).singularValues();
      if (B.allFinite() && sigma(0) <= kMaxSecantGain && sigma(2) >= kMinSecantGain) secant_ = B;
    }
  }
  secant_model_ = step.model_tip;
  secant_measured_ = r;
  // Newton's step on the limb's response to the model tip: the model tip that should put the limb's on the goal.
  const Eigen::Vector3d target = step.model_tip + secant_.partialPivLu().solve(step.goal - r);
  const int sent = step.corrections + 1;
  // A single command from the state the limb is in first; when its model tip cannot come close to the target
  // (the stuck profiles bound what one command reaches), an approach maneuver, if the goal has the commands left.
  const RefineResult single = refiner().refine(target, step.tensions, step.tensions, friction_);
  if (single.status == RefineStatus::kSolverFailed) {
    throw std::runtime_error("the IK model could not be solved for a correction: " + single.message);
  }
  if (!(withinReach(refiner().options(), single.distance) || single.distance <= kSingleCommandMiss * error)) {
    const RefineResult plan = planner_.plan(target, step.tensions, step.tensions, friction_);
    if (plan.status != RefineStatus::kSolverFailed && plan.reachable && sent + plan.commands() <= max_commands_) {
      step.maneuvers += plan.maneuver() ? 1 : 0;
      queue(plan);
      return sendPending(step);
    }
  }
  pending_.assign(1, single.tensions);
  return sendPending(step);  // the nearest single command when no maneuver fits
}

Eigen::Vector2d ClosedLoopIk::coContraction(const Eigen::Vector4d& T) const {
  const RefinerOptions& o = refiner().options();
  switch (o.redundancy) {
    case Redundancy::kMinTension: return Eigen::Vector2d::Zero();
    case Redundancy::kPretension: return Eigen::Vector2d::Constant(std::min(o.pretension, refiner().maxTension()));
    case Redundancy::kMinChange: break;
  }
  return Eigen::Vector2d(std::min(T(0), T(2)), std::min(T(1), T(3)));
}

}  // namespace inverse_node
}  // namespace kt_inverse
