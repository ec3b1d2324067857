#include "live_inverse_model.hpp"

#include <stdexcept>
#include <utility>

namespace kt_inverse {
namespace inverse_node {
namespace {

// ClosedLoopIk owns its warm start; each set's ClosedLoopIk borrows the one learned model instead, so that a new set
// continues its history.
class BorrowedPredictor : public TensionPredictor {
 public:
  explicit BorrowedPredictor(TensionPredictor& model) : model_(model) {}
  ModelKind kind() const override { return model_.kind(); }
  void reset() override { model_.reset(); }
  Eigen::Vector4d predict(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) override {
    return model_.predict(r, T, r_d);
  }

 private:
  TensionPredictor& model_;
};

}  // namespace

LiveInverseModel::LiveInverseModel(std::unique_ptr<TensionPredictor> learned, const InverseNodeParameters& p,
                                   std::vector<SolvedManeuver> experience)
    : learned_(std::move(learned)), experience_(std::move(experience)) {
  if (!learned_) throw std::invalid_argument("LiveInverseModel needs a learned model");
  closed_loop_ = makeClosedLoop(p);
}

LiveInverseModel::~LiveInverseModel() = default;

std::unique_ptr<ClosedLoopIk> LiveInverseModel::makeClosedLoop(const InverseNodeParameters& p) {
  if (!p.refine) return nullptr;
  auto closed_loop =
      std::make_unique<ClosedLoopIk>(std::make_unique<BorrowedPredictor>(*learned_), p.ikModel(), p.solver, p.refiner,
                                     p.feedback, p.maneuverOptions(), p.steps_per_waypoint, p.adaptation);
  if (!experience_.empty() && p.maneuvers && p.model.tendon_friction > 0.0)
    if (auto problem = closed_loop->setExperience(experience_))
      throw std::invalid_argument("the maneuver experience: " + *problem);
  return closed_loop;
}

void LiveInverseModel::reset() {
  if (closed_loop_) {
    closed_loop_->reset();  // the learned model's too
  } else {
    learned_->reset();
  }
}

Eigen::Vector4d LiveInverseModel::predict(const Eigen::Vector3d& r, const Eigen::Vector4d& T,
                                          const Eigen::Vector3d& r_d) {
  return closed_loop_ ? closed_loop_->predict(r, T, r_d) : learned_->predict(r, T, r_d);
}

void LiveInverseModel::stage(const InverseNodeParameters& p) { staged_ = makeClosedLoop(p); }

bool LiveInverseModel::apply() {
  if (!staged_) return false;
  std::unique_ptr<ClosedLoopIk> next = std::move(*staged_);
  staged_.reset();
  // The IK model's friction state is the limb's history of commands: a new set keeps it. (Switching refinement on or
  // off with friction is refused before it gets here: the raw commands would not be in it.)
  if (next && closed_loop_) {
    next->setFrictionState(closed_loop_->frictionState());
    // What the set in use has solved, unless it is a refit's (the new set plans on the configured model: refused, or
    // nothing solved yet, and the new set keeps the configured experience).
    const std::vector<SolvedManeuver> solved = closed_loop_->experience();
    if (!solved.empty()) next->setExperience(solved);
  }
  closed_loop_ = std::move(next);
  return true;
}

}  // namespace inverse_node
}  // namespace kt_inverse
