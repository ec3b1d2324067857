// kt/solve_tip's query without a master (solve_tip_service.hpp, solve_tip_adapter.hpp): every answer's commands are
// replayed on an independent forward solver, from the seed's state, to check that they put the tip where the answer
// says.
#include "solve_tip_adapter.hpp"
#include "solve_tip_service.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_inverse/default_model.hpp"
#include "kt_inverse/maneuver_experience.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

namespace kt_inverse {
namespace inverse_node {
namespace {

using kt_cosserat_sim::LimbModel;
using kt_cosserat_sim::SolverOptions;

LimbModel limbModel(double tendon_friction = 0.0) {
  LimbModel model;
  model.tendon_friction = tendon_friction;
  return model;
}

TipSolver makeSolver(const LimbModel& model, const RefinerOptions& refiner = RefinerOptions{}) {
  return TipSolver(loadPredictor(shippedModelPath(ModelKind::kFfnn)), model, SolverOptions{}, refiner,
                   ManeuverOptions{});
}

// The limb as the IK model describes it, solved independently of the solver under test.
class Limb {
 public:
  explicit Limb(const LimbModel& model) : solver_(kt_cosserat_sim::makeForwardSolver(model, SolverOptions{})) {}
  Eigen::Vector3d apply(const Eigen::Vector4d& T) {
    const kt_cosserat_sim::RodSolution s = solver_->solve(T);
    EXPECT_TRUE(s.converged) << s.message;
    return s.tipPosition();
  }
  // The limb pulled on from rest to `seed`, then the answer's commands in order: the tip after the last.
  Eigen::Vector3d replay(const Eigen::Vector4d& seed, const TipAnswer& answer) {
    solver_->setFrictionState(kt_cosserat_sim::FrictionState{});
    Eigen::Vector3d tip = apply(seed);
    for (const Eigen::Vector4d& command : answer.plan) tip = apply(command);
    return tip;
  }

 private:
  std::unique_ptr<kt_cosserat_sim::ForwardSolver> solver_;
};

TipQuery seeded(const Eigen::Vector3d& target, const Eigen::Vector4d& seed = Eigen::Vector4d::Zero()) {
  TipQuery query;
  query.target = target;
  query.seed = seed;
  return query;
}

// The shipped maneuver experience of the limb at friction 0.2: a solver of that IK model starts from it and still
// answers with commands that reach the target; one of another friction refuses it and stays as it was.
TEST(SolveTip, StartsFromAManeuverExperienceOfItsIkModelOnly) {
  const std::vector<std::string> shipped = shippedExperiencePaths();
  ASSERT_FALSE(shipped.empty());
  const std::vector<SolvedManeuver> experience = readExperienceFile(shipped.front());
  TipSolver other = makeSolver(limbModel(0.3));
  const std::optional<std::string> refused = other.setExperience(experience);
  ASSERT_TRUE(refused.has_value());
  EXPECT_NE(std::string::npos, refused->find("is not of this limb")) << *refused;

  const LimbModel model = limbModel(0.2);
  TipSolver solver = makeSolver(model);
  ASSERT_EQ(std::nullopt, solver.setExperience(experience));
  Limb limb(model);
  for (const std::size_t k : {std::size_t{0}, experience.size() / 2, experience.size() - 1}) {
    const Eigen::Vector3d target = experience[k].tip;
    const TipAnswer answer = solver.solve(seeded(target), LimbSnapshot{});
    ASSERT_EQ(TipStatus::kReached, answer.status) << k << ": " << answer.message;
    EXPECT_LT((limb.replay(Eigen::Vector4d::Zero(), answer) - target).norm(), RefinerOptions{}.tip_tolerance + 1e-8)
        << k;
  }
}

TEST(SolveTip, AReachableTargetGivesTensionsWhoseTipIsOnIt) {
  const LimbModel model = limbModel();
  TipSolver solver = makeSolver(model);
  Limb limb(model);
  for (const Eigen::Vector4d& known : {Eigen::Vector4d(3, 9, 1, 4), Eigen::Vector4d(6, 2, 5, 1)}) {
    const Eigen::Vector3d target = limb.apply(known);
    const TipAnswer answer = solver.solve(seeded(target), LimbSnapshot{});
    ASSERT_EQ(answer.status, TipStatus::kReached) << answer.message;
    EXPECT_TRUE(answer.message.empty());
    EXPECT_TRUE(answer.reachable);
    ASSERT_EQ(answer.plan.size(), 1u);  // no friction: one command
    EXPECT_EQ(answer.plan.back(), answer.tension);
    EXPECT_TRUE((answer.tension.array() >= 0.0).all() && (answer.tension.array() <= model.max_tension).all());
    EXPECT_LT((limb.replay(Eigen::Vector4d::Zero(), answer) - target).norm(), 1e-5);
    EXPECT_LT((answer.model_tip - target).norm(), 1e-5);
    EXPECT_NEAR(answer.nearest_distance, (answer.model_tip - target).norm(), 1e-12);
  }
}

TEST(SolveTip, WithoutASeedTheMeasuredStateIsTheStartAndWithNeitherItIsRejected) {
  const LimbModel model = limbModel();
  TipSolver solver = makeSolver(model);
  Limb limb(model);
  const Eigen::Vector3d target = limb.apply(Eigen::Vector4d(3, 9, 1, 4));
  TipQuery query;
  query.target = target;
  const TipAnswer none = solver.solve(query, LimbSnapshot{});
  EXPECT_EQ(none.status, TipStatus::kRejected);
  EXPECT_NE(none.message.find("no seed"), std::string::npos) << none.message;
  EXPECT_TRUE(none.plan.empty());
  LimbSnapshot snapshot;
  snapshot.measured = Measurement{limb.apply(Eigen::Vector4d(1, 1, 1, 1)), Eigen::Vector4d(1, 1, 1, 1), 0};
  const TipAnswer answer = solver.solve(query, snapshot);
  ASSERT_EQ(answer.status, TipStatus::kReached) << answer.message;
  EXPECT_LT((limb.apply(answer.tension) - target).norm(), 1e-5);
}

TEST(SolveTip, AnUnreachableTargetGetsTheNearestReachableTip) {
  const LimbModel model = limbModel();
  TipSolver solver = makeSolver(model);
  Limb limb(model);
  const Eigen::Vector3d rest = limb.apply(Eigen::Vector4d::Zero());
  const Eigen::Vector3d target = 1.2 * rest;  // beyond the tip of the straight, inextensible limb
  const TipAnswer answer = solver.solve(seeded(target), LimbSnapshot{});
  ASSERT_EQ(answer.status, TipStatus::kUnreachable) << answer.message;
  EXPECT_FALSE(answer.reachable);
  EXPECT_NE(answer.message.find("mm away"), std::string::npos) << answer.message;
  // The nearest reachable tip: the rest tip (0.2 x the limb's length away), and the tensions give it.
  EXPECT_NEAR(answer.nearest_distance, (target - rest).norm(), 1e-4);
  EXPECT_LT((limb.replay(Eigen::Vector4d::Zero(), answer) - answer.model_tip).norm(), 1e-6);
  EXPECT_TRUE(answer.tension.allFinite());
}

TEST(SolveTip, BadOptionsAndSeedsAreRejectedAndAGoodQueryIsAnsweredAfterThem) {
  const LimbModel model = limbModel();
  TipSolver solver = makeSolver(model);
  Limb limb(model);
  const Eigen::Vector3d target = limb.apply(Eigen::Vector4d(3, 9, 1, 4));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<TipQuery> bad;
  for (const char* redundancy : {"bogus", "pretension=99", "pretension=-1", "pretension=nan"}) {
    bad.push_back(seeded(target));
    bad.back().redundancy = redundancy;
  }
  for (const Eigen::Vector4d& seed : {Eigen::Vector4d(nan, 0, 0, 0), Eigen::Vector4d(-1, 0, 0, 0),
                                      Eigen::Vector4d(0, 0, 11, 0), Eigen::Vector4d(0, 1e300, 0, 0)})
    bad.push_back(seeded(target, seed));
  bad.push_back(seeded(Eigen::Vector3d(nan, 0, 0)));
  for (const double timeout : {-1.0, nan, std::numeric_limits<double>::infinity()}) {
    bad.push_back(seeded(target));
    bad.back().timeout = timeout;
  }
  for (const TipQuery& query : bad) {
    const TipAnswer answer = solver.solve(query, LimbSnapshot{});
    EXPECT_EQ(answer.status, TipStatus::kRejected) << query.redundancy << ": " << answer.message;
    EXPECT_FALSE(answer.message.empty());
    EXPECT_FALSE(answer.tension.allFinite());
  }
  const TipAnswer good = solver.solve(seeded(target), LimbSnapshot{});
  ASSERT_EQ(good.status, TipStatus::kReached) << good.message;
  EXPECT_LT((limb.apply(good.tension) - target).norm(), 1e-5);
}

TEST(SolveTip, TheRedundancyOptionPicksAmongTheTensionsThatReach) {
  const LimbModel model = limbModel();
  TipSolver solver = makeSolver(model);
  Limb limb(model);
  const Eigen::Vector3d target = limb.apply(Eigen::Vector4d(3, 9, 1, 4));
  const TipAnswer node_default = solver.solve(seeded(target), LimbSnapshot{});  // min_tension
  TipQuery query = seeded(target);
  query.redundancy = "pretension=2";
  const TipAnswer pretensioned = solver.solve(query, LimbSnapshot{});
  ASSERT_EQ(node_default.status, TipStatus::kReached) << node_default.message;
  ASSERT_EQ(pretensioned.status, TipStatus::kReached) << pretensioned.message;
  // Four tensions, three tip coordinates: one free direction, along which each objective has its own optimum.
  auto pretension_error = [](const Eigen::Vector4d& T) {
    return std::hypot(std::min(T(0), T(2)) - 2.0, std::min(T(1), T(3)) - 2.0);
  };
  EXPECT_LT(pretension_error(pretensioned.tension) + 0.1, pretension_error(node_default.tension));
  EXPECT_LT(node_default.tension.sum() + 0.1, pretensioned.tension.sum());
  EXPECT_LT((limb.apply(pretensioned.tension) - target).norm(), 1e-5);
  EXPECT_LT((limb.apply(node_default.tension) - target).norm(), 1e-5);
  // Back to the default: the default planner's answer again.
  const TipAnswer again = solver.solve(seeded(target), LimbSnapshot{});
  EXPECT_LT((again.tension - node_default.tension).norm(), 1e-6);
}

TEST(SolveTip, TheIkModelTheNodePlansOnNowIsTheOneSolved) {
  const LimbModel model = limbModel();
  LimbModel refit = model;
  refit.material.youngs_modulus *= 1.2;
  TipSolver solver = makeSolver(model);
  Limb limb(model), stiff(refit);
  const Eigen::Vector3d target = stiff.apply(Eigen::Vector4d(2, 6, 1, 3));
  LimbSnapshot snapshot;
  snapshot.model = refit;
  const TipAnswer on_refit = solver.solve(seeded(target), snapshot);
  ASSERT_EQ(on_refit.status, TipStatus::kReached) << on_refit.message;
  EXPECT_LT((stiff.apply(on_refit.tension) - target).norm(), 1e-5);
  // The tips of a stiffer limb lie off the configured model's (thin) reachable set.
  snapshot.model = model;
  const TipAnswer on_model = solver.solve(seeded(target), snapshot);
  EXPECT_EQ(on_model.status, TipStatus::kUnreachable) << on_model.message;
  EXPECT_GT(on_model.nearest_distance, 1e-4);
  EXPECT_LT((limb.apply(on_model.tension) - on_model.model_tip).norm(), 1e-6);
}

TEST(SolveTip, UnderFrictionTheSeedChangesTheAnswerAndEachPlanReachesTheTargetFromItsSeed) {
  const LimbModel model = limbModel(0.2);
  TipSolver solver = makeSolver(model);
  Limb limb(model);
  // The tip of (4, 6, 1, 1) pulled on from rest: one command from rest gives it; from a pull past it (8, 8, 2, 2),
  // where releasing sticks the tendons' distal parts, one command does not (hysteresis).
  const Eigen::Vector3d target = limb.apply(Eigen::Vector4d(4, 6, 1, 1));
  const Eigen::Vector4d seeds[] = {Eigen::Vector4d::Zero(), Eigen::Vector4d(8, 8, 2, 2)};
  std::vector<TipAnswer> answers;
  for (const Eigen::Vector4d& seed : seeds) {
    answers.push_back(solver.solve(seeded(target, seed), LimbSnapshot{}));
    const TipAnswer& answer = answers.back();
    ASSERT_EQ(answer.status, TipStatus::kReached) << "seed " << seed.transpose() << ": " << answer.message;
    EXPECT_LT((limb.replay(seed, answer) - target).norm(), 1e-5) << "seed " << seed.transpose();
  }
  EXPECT_EQ(answers[0].plan.size(), 1u);
  EXPECT_GT(answers[1].plan.size(), 1u);
  // The seed's single command from rest, applied from the seed's state instead, misses the target.
  TipAnswer from_rest_only = answers[0];
  EXPECT_GT((limb.replay(seeds[1], from_rest_only) - target).norm(), 1e-4);
}

TEST(SolveTip, APassedTimeoutFailsAndTheSolverAnswersNormallyAfterIt) {
  const LimbModel model = limbModel(0.2);
  TipSolver solver = makeSolver(model);
  Limb limb(model);
  limb.apply(Eigen::Vector4d(8, 8, 2, 2));
  const Eigen::Vector3d target = limb.apply(Eigen::Vector4d(4, 6, 1, 1));
  TipQuery query = seeded(target);
  query.timeout = 1e-9;
  const TipAnswer timed_out = solver.solve(query, LimbSnapshot{});
  EXPECT_EQ(timed_out.status, TipStatus::kFailed);
  EXPECT_NE(timed_out.message.find("timeout"), std::string::npos) << timed_out.message;
  EXPECT_TRUE(timed_out.plan.empty());
  // A timeout that does not pass changes nothing: the answer of a fresh solver without one; one far beyond any
  // clock's range is no limit.
  query.timeout = 1e300;
  const TipAnswer endless = solver.solve(query, LimbSnapshot{});
  EXPECT_EQ(endless.status, TipStatus::kReached) << endless.message;
  query.timeout = 600.0;
  const TipAnswer in_time = solver.solve(query, LimbSnapshot{});
  TipSolver fresh = makeSolver(model);
  const TipAnswer unlimited = fresh.solve(seeded(target), LimbSnapshot{});
  ASSERT_EQ(in_time.status, TipStatus::kReached) << in_time.message;
  ASSERT_EQ(unlimited.status, TipStatus::kReached) << unlimited.message;
  ASSERT_EQ(in_time.plan.size(), unlimited.plan.size());
  for (std::size_t i = 0; i < in_time.plan.size(); ++i) EXPECT_LT((in_time.plan[i] - unlimited.plan[i]).norm(), 1e-6);
}

TEST(SolveTip, TheResponseCarriesTheAnswerAndThePlanInOrder) {
  TipAnswer answer;
  answer.status = TipStatus::kUnreachable;
  answer.message = "unreachable";
  answer.tension = Eigen::Vector4d(5, 6, 7, 8);
  answer.model_tip = Eigen::Vector3d(0.1, 0.2, 0.3);
  answer.nearest_distance = 0.01;
  answer.plan = {Eigen::Vector4d::Zero(), Eigen::Vector4d(1, 2, 3, 4), answer.tension};
  const kt_msgs::SolveTip::Response response = tipResponse(answer);
  EXPECT_EQ(response.status, kt_msgs::SolveTip::Response::UNREACHABLE);
  EXPECT_EQ(response.message, "unreachable");
  EXPECT_EQ(response.commands, 3);
  ASSERT_EQ(response.plan.size(), 12u);
  EXPECT_EQ(response.plan[4], 1.0);
  EXPECT_EQ(response.plan[11], 8.0);
  EXPECT_EQ(response.tension[2], 7.0);
  EXPECT_EQ(response.model_tip.z, 0.3);
  EXPECT_EQ(response.nearest_distance, 0.01);
  EXPECT_FALSE(response.reachable);
  const kt_msgs::SolveTip::Response rejected = rejectedTipResponse("no transform");
  EXPECT_EQ(rejected.status, kt_msgs::SolveTip::Response::REJECTED);
  EXPECT_EQ(rejected.commands, 0);
  EXPECT_TRUE(std::isnan(rejected.nearest_distance));
  kt_msgs::SolveTip::Request request;
  request.use_seed = false;
  request.seed_tension = {1, 2, 3, 4};
  request.timeout = 0.5;
  request.redundancy = "min_change";
  RefinerOptions node_refiner;
  node_refiner.redundancy = Redundancy::kPretension;
  node_refiner.pretension = 1.5;
  const TipQuery query = tipQuery(request, Eigen::Vector3d(1, 2, 3), node_refiner);
  EXPECT_FALSE(query.seed.has_value());
  EXPECT_EQ(query.target, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(query.timeout, 0.5);
  EXPECT_EQ(query.redundancy, "min_change");
  request.use_seed = true;
  request.redundancy.clear();  // the node's
  const TipQuery seeded_query = tipQuery(request, Eigen::Vector3d::Zero(), node_refiner);
  EXPECT_EQ(*seeded_query.seed, Eigen::Vector4d(1, 2, 3, 4));
  EXPECT_EQ(seeded_query.redundancy, redundancyName(node_refiner));
}

}  // namespace
}  // namespace inverse_node
}  // namespace kt_inverse
