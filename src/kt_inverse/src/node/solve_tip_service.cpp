#include "solve_tip_service.hpp"

#include "kt_cosserat_sim/limb_file.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace kt_inverse {
namespace inverse_node {
namespace {

// s: a longer timeout is no limit (a deadline that far ahead would overflow steady_clock's nanoseconds).
constexpr double kLongestTimeout = 1e6;

std::unique_ptr<TensionPredictor> checked(std::unique_ptr<TensionPredictor> guess) {
  if (!guess) throw std::invalid_argument("TipSolver needs a learned model for its warm start");
  return guess;
}

TipAnswer refusal(TipStatus status, std::string why) {
  TipAnswer answer;
  answer.status = status;
  answer.message = std::move(why);
  return answer;
}

// Clears the planner's deadline however the solve ends.
class DeadlineScope {
 public:
  DeadlineScope(ManeuverPlanner& planner, const Deadline& deadline) : planner_(planner) {
    planner_.setDeadline(deadline);
  }
  ~DeadlineScope() { planner_.setDeadline(std::nullopt); }
  DeadlineScope(const DeadlineScope&) = delete;
  DeadlineScope& operator=(const DeadlineScope&) = delete;

 private:
  ManeuverPlanner& planner_;
};

}  // namespace

TipSolver::TipSolver(std::unique_ptr<TensionPredictor> guess, const kt_cosserat_sim::LimbModel& model,
                     const kt_cosserat_sim::SolverOptions& solver, const RefinerOptions& refiner,
                     const ManeuverOptions& maneuvers)
    : guess_(checked(std::move(guess))),
      model_(model),
      solver_(solver),
      refiner_(refiner),
      maneuvers_(maneuvers),
      default_planner_(model, solver, refiner, maneuvers) {}

TipSolver::~TipSolver() = default;

ManeuverPlanner& TipSolver::planner(const RefinerOptions& options) {
  const std::string name = redundancyName(options);
  if (name == redundancyName(refiner_)) return default_planner_;
  if (!other_planner_ || other_redundancy_ != name) {
    other_planner_.reset();
    other_planner_.emplace(model_, solver_, options, maneuvers_);
    learnExperience(*other_planner_);
    other_redundancy_ = name;
  }
  return *other_planner_;
}

void TipSolver::useModel(const kt_cosserat_sim::LimbModel& model) {
  if (kt_cosserat_sim::compareLimbModels(model, model_).empty()) return;
  default_planner_ = ManeuverPlanner(model, solver_, refiner_, maneuvers_);
  other_planner_.reset();
  model_ = model;
  learnExperience(default_planner_);
}

void TipSolver::learnExperience(ManeuverPlanner& planner) const {
  // Only the IK model's that setExperience checked: another model's planner starts without.
  if (!experience_.empty() && kt_cosserat_sim::compareLimbModels(model_, experience_model_).empty())
    planner.learn(experience_);
}

std::optional<std::string> TipSolver::setExperience(const std::vector<SolvedManeuver>& maneuvers) {
  ManeuverPlanner planner(model_, solver_, refiner_, maneuvers_);
  if (auto problem = planner.learn(maneuvers)) return problem;
  default_planner_ = std::move(planner);
  other_planner_.reset();
  experience_ = maneuvers;
  experience_model_ = model_;
  return std::nullopt;
}

TipAnswer TipSolver::solve(const TipQuery& query, const LimbSnapshot& limb) {
  if (!query.target.allFinite()) return refusal(TipStatus::kRejected, "the target is not finite");
  if (!(query.timeout >= 0.0) || !std::isfinite(query.timeout)) {
    std::ostringstream why;
    why << "timeout = " << query.timeout << " s must be finite and not negative (0: no limit)";
    return refusal(TipStatus::kRejected, why.str());
  }
  RefinerOptions options = refiner_;
  if (!query.redundancy.empty()) {
    if (const auto problem = parseRedundancy(query.redundancy, options))
      return refusal(TipStatus::kRejected, "redundancy: " + *problem);
    if (const auto problem = validate(options, model_.max_tension))
      return refusal(TipStatus::kRejected, "redundancy: " + *problem);
  }
  if (query.seed) {
    if (const auto problem = kt_cosserat_sim::validateTensions(*query.seed, model_.max_tension))
      return refusal(TipStatus::kRejected, "seed_tension: " + *problem);
  } else if (!limb.measured) {
    return refusal(TipStatus::kRejected, "no seed given and no measured limb state has arrived yet");
  }
  ManeuverPlanner* chosen = nullptr;
  try {
    if (limb.model) useModel(*limb.model);
    chosen = &planner(options);
  } catch (const std::invalid_argument& e) {
    return refusal(TipStatus::kFailed, std::string("the IK model's planner: ") + e.what());
  }
  const auto start = std::chrono::steady_clock::now();
  const Deadline deadline = query.timeout > 0.0 && query.timeout < kLongestTimeout
                                ? Deadline(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                       std::chrono::duration<double>(query.timeout)))
                                : std::nullopt;
  DeadlineScope scope(*chosen, deadline);
  try {
    return plan(*chosen, query, limb);
  } catch (const DeadlinePassed&) {
    std::ostringstream why;
    why.precision(4);
    why << "timeout: no answer within " << query.timeout << " s (the solve was abandoned after "
        << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << " s)";
    return refusal(TipStatus::kFailed, why.str());
  } catch (const NonFinitePrediction& e) {
    return refusal(TipStatus::kFailed, std::string("the learned model failed: ") + e.what());
  } catch (const std::exception& e) {
    // The learned model refusing its input (std::invalid_argument), or the IK model failing.
    return refusal(TipStatus::kFailed, std::string("the solve failed: ") + e.what());
  }
}

TipAnswer TipSolver::plan(ManeuverPlanner& planner, const TipQuery& query, const LimbSnapshot& limb) {
  TipRefiner& refiner = planner.refiner();
  const double max_tension = model_.max_tension;
  // The state the command would be sent from: tip and tensions for the learned model's state token, the friction
  // state for the planner.
  Eigen::Vector3d tip;
  Eigen::Vector4d T;
  kt_cosserat_sim::FrictionState friction;
  if (query.seed || !limb.friction) {
    T = query.seed ? *query.seed : clampTensions(limb.measured->tension, max_tension);
    const std::optional<Eigen::Vector3d> seed_tip = refiner.tip(T, kt_cosserat_sim::FrictionState{}, &friction);
    if (!seed_tip) return refusal(TipStatus::kFailed, "the IK model cannot be solved for the seed tensions");
    tip = query.seed ? *seed_tip : limb.measured->tip;
  } else {
    T = clampTensions(limb.measured->tension, max_tension);
    tip = limb.measured->tip;
    friction = *limb.friction;
  }
  // A sequence of its own: the learned model's history holds this query alone.
  guess_->reset();
  const Eigen::Vector4d guess = clampTensions(guess_->predict(tip, T, query.target), max_tension);
  guess_->reset();
  const RefineResult result = planner.plan(query.target, guess, T, friction);
  if (result.status == RefineStatus::kSolverFailed)
    return refusal(TipStatus::kFailed, "the IK model could not be solved: " + result.message);
  TipAnswer answer;
  answer.tension = result.tensions;
  answer.model_tip = result.tip;
  answer.nearest_distance = result.distance;
  answer.reachable = result.reachable;
  answer.plan = result.approach;
  answer.plan.push_back(result.tensions);
  if (result.reachable) {
    answer.status = TipStatus::kReached;
    return answer;
  }
  answer.status = TipStatus::kUnreachable;
  std::ostringstream why;
  why.precision(4);
  why << (result.status == RefineStatus::kNearest ? "unreachable on the IK model: the nearest reachable tip is "
                                                  : "not reached within the search's limits: the nearest tip found is ")
      << 1e3 * result.distance << " mm away";
  answer.message = why.str();
  return answer;
}

}  // namespace inverse_node
}  // namespace kt_inverse
