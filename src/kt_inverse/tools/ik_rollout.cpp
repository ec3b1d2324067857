#include "ik_rollout.hpp"

#include <chrono>
#include <stdexcept>

namespace kt_inverse {
namespace {

RolloutStep refusal(RolloutStep s, const char* problem) {
  s.refused = true;
  s.problem = problem;
  return s;
}

}  // namespace

IkRollout::IkRollout(std::unique_ptr<TensionPredictor> predictor, const kt_cosserat_sim::cli::ModelFlags& flags,
                     const std::optional<RefinerOptions>& refine, const ManeuverOptions& maneuvers)
    : predictor_(std::move(predictor)),
      max_tension_(flags.model().max_tension),
      length_(flags.model().geometry.length) {
  if (auto problem = flags.validate()) throw std::invalid_argument(*problem);
  const kt_cosserat_sim::LimbFile limb = flags.effectiveLimb();
  solver_ = kt_cosserat_sim::makeForwardSolver(limb.model, limb.solver, limb.solver_kind);
  if (refine) {
    refiner_.emplace(limb.model, limb.solver, *refine, maneuvers);
    refiner_options_ = *refine;
  }
  const kt_cosserat_sim::RodSolution rest = solver_->solve(kt_cosserat_sim::Tensions::Zero());
  if (!rest.converged || rest.p.empty())
    throw std::runtime_error("the simulator cannot solve the rest state: " + rest.message);
  rest_tip_ = rest.tipPosition();
  reset();
}

void IkRollout::setRefining(bool on) {
  if (on && !refiner_) throw std::logic_error("IkRollout::setRefining: this rollout was made without refinement");
  refining_ = on;
}

void IkRollout::reset() {
  predictor_->reset();
  // A sequence does not depend on what ran before it (kt_evaluate interleaves raw and refined loops): the limb at rest,
  // its tendons too (with friction, the shape depends on how the tensions got where they are).
  solver_->resetWarmStart();
  solver_->setFrictionState(kt_cosserat_sim::FrictionState{});
  tip_ = rest_tip_;
  tensions_.setZero();
}

RolloutStep IkRollout::step(const Eigen::Vector3d& goal) {
  RolloutStep s;
  s.tip = tip_;
  try {
    s.predicted = predictor_->predict(tip_, tensions_, goal);
  } catch (const std::invalid_argument& e) {  // the predictor rolled the step back: nothing has changed
    return refusal(std::move(s), e.what());
  } catch (const NonFinitePrediction& e) {
    return refusal(std::move(s), e.what());
  }
  s.tensions = clampTensions(s.predicted, max_tension_);
  if (refines()) {
    const auto t0 = std::chrono::steady_clock::now();
    // From the simulator's friction state: the state the limb is in when this command is sent.
    s.refined = refiner_->plan(goal, s.tensions, tensions_, solver_->frictionState());
    s.refine_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    // A refiner whose model failed for the guess leaves the clamped prediction (the simulator then says why).
    if (s.refined->status != RefineStatus::kSolverFailed) s.tensions = s.refined->tensions;
  }
  // A maneuver's earlier commands first; one the simulator cannot solve leaves the state as it was.
  const kt_cosserat_sim::FrictionState before = solver_->frictionState();
  kt_cosserat_sim::RodSolution rod;
  if (s.refined && s.refined->status != RefineStatus::kSolverFailed) {
    for (const Eigen::Vector4d& command : s.refined->approach) {
      rod = solver_->solve(command);
      if (!rod.converged || rod.p.empty()) break;
      s.approach_tips.push_back(rod.tipPosition());
    }
  }
  if (s.refined && s.approach_tips.size() < s.refined->approach.size()) {
    s.tensions = s.refined->approach[s.approach_tips.size()];
  } else {
    rod = solver_->solve(s.tensions);
  }
  s.solved = rod.converged && !rod.p.empty();
  if (!s.solved) {
    solver_->setFrictionState(before);
    s.approach_tips.clear();
    s.problem = rod.message.empty() ? std::string(kt_cosserat_sim::toString(rod.status)) : rod.message;
    return s;
  }
  s.tip = rod.tipPosition();
  tip_ = s.tip;
  tensions_ = s.tensions;
  return s;
}

}  // namespace kt_inverse
