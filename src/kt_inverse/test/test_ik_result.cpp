// makeIkResult: the status and the reason of a waypoint's kt/ik_result from its outcome, SI units, NaN where the
// model side was not computed (~refine off); the validation of the node's exact-IK parameters.
#include "closed_loop_ik.hpp"
#include "ik_result.hpp"
#include "inverse_node_parameters.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_inverse/tension_predictor.hpp"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <string>

namespace kt_inverse {
namespace inverse_node {
namespace {

WaypointOutcome outcome(double measured_offset, bool reachable) {
  WaypointOutcome o;
  o.waypoint.target = Eigen::Vector3d(0.5, 0.1, 0.1);
  o.waypoint.stamp_ns = 1234567890123;
  o.steps = 3;
  o.tension = Eigen::Vector4d(1, 2, 0, 0);
  IkStep model;
  model.goal = o.waypoint.target;
  model.model_tip = o.waypoint.target + Eigen::Vector3d(0, 0, reachable ? 0.0 : 0.02);
  model.reachable = reachable;
  model.nearest_distance = reachable ? 0.0 : 0.02;
  o.model = model;
  o.measured_tip = o.waypoint.target + Eigen::Vector3d(measured_offset, 0, 0);
  return o;
}

TEST(IkResult, ReachedWithinTolerance) {
  const kt_msgs::IkResult r = makeIkResult(outcome(0.0004, true), 0.0005, "limb_base");
  EXPECT_EQ(r.status, kt_msgs::IkResult::REACHED);
  EXPECT_TRUE(r.message.empty());
  EXPECT_TRUE(r.refined && r.reachable);
  EXPECT_NEAR(r.error, 0.0004, 1e-15);
  EXPECT_EQ(r.header.stamp.toNSec(), 1234567890123u);
  EXPECT_EQ(r.header.frame_id, "limb_base");
  EXPECT_EQ(r.steps, 3);
  EXPECT_DOUBLE_EQ(r.tension[1], 2.0);
  EXPECT_DOUBLE_EQ(r.goal.x, 0.5);
}

TEST(IkResult, NotReachedAndUnreachableSayWhy) {
  const kt_msgs::IkResult missed = makeIkResult(outcome(0.003, true), 0.0005, "limb_base");
  EXPECT_EQ(missed.status, kt_msgs::IkResult::NOT_REACHED);
  EXPECT_NE(missed.message.find("3 mm"), std::string::npos) << missed.message;
  const kt_msgs::IkResult far = makeIkResult(outcome(0.02, false), 0.0005, "limb_base");
  EXPECT_EQ(far.status, kt_msgs::IkResult::UNREACHABLE);
  EXPECT_FALSE(far.reachable);
  EXPECT_DOUBLE_EQ(far.nearest_distance, 0.02);
  EXPECT_DOUBLE_EQ(far.model_tip.z, 0.12);
  EXPECT_NE(far.message.find("20 mm"), std::string::npos) << far.message;
  // A limb that reaches a goal its model cannot (a mismatch) has reached it.
  EXPECT_EQ(makeIkResult(outcome(0.0001, false), 0.0005, "limb_base").status, kt_msgs::IkResult::REACHED);
}

// A goal 0.02 mm off the IK model's reachable tips (on the side away from the co-contractions' shell), through
// ClosedLoopIk and makeIkResult: reachable within the default reach tolerance (0.05 mm), unreachable with 1 um; the
// nearest distance reported either way. With a node tolerance below 0.02 mm the limb (here the model itself) cannot
// reach it: NOT_REACHED when the model reaches it within the reach tolerance, UNREACHABLE when it does not.
TEST(IkResult, AGoalWithinTheReachToleranceIsReachableAndItsNearestDistanceReported) {
  auto solver = kt_cosserat_sim::makeForwardSolver(kt_cosserat_sim::LimbModel{}, kt_cosserat_sim::SolverOptions{});
  const auto tip = [&](const Eigen::Vector4d& T) { return Eigen::Vector3d(solver->solve(T).tipPosition()); };
  const Eigen::Vector4d T(2, 0, 0, 3);
  const Eigen::Vector3d on = tip(T);
  Eigen::Vector3d normal = (tip(Eigen::Vector4d(2.02, 0, 0, 3)) - on).cross(tip(Eigen::Vector4d(2, 0, 0, 3.02)) - on);
  normal.normalize();
  if ((tip(T + Eigen::Vector4d::Constant(3)) - on).dot(normal) > 0.0) normal = -normal;
  const Eigen::Vector3d goal = on + 2e-5 * normal, rest = tip(Eigen::Vector4d::Zero());
  for (const double reach : {RefinerOptions{}.reach_tolerance, 1e-6}) {
    SCOPED_TRACE(reach);
    RefinerOptions refiner;
    refiner.reach_tolerance = reach;
    ClosedLoopIk ik(loadPredictor(shippedModelPath(ModelKind::kFfnn)), kt_cosserat_sim::LimbModel{},
                    kt_cosserat_sim::SolverOptions{}, refiner, FeedbackOptions{});
    WaypointOutcome o;
    o.waypoint.target = goal;
    o.steps = 1;
    o.tension = ik.predict(rest, Eigen::Vector4d::Zero(), goal);
    ASSERT_TRUE(ik.last().has_value());
    o.model = *ik.last();
    o.measured_tip = tip(o.tension);
    const bool within = reach > 2e-5;
    EXPECT_EQ(o.model->reachable, within);
    const kt_msgs::IkResult reached = makeIkResult(o, 0.0005, "limb_base");
    EXPECT_EQ(reached.status, kt_msgs::IkResult::REACHED) << reached.message;
    EXPECT_EQ(reached.reachable, within);
    EXPECT_NEAR(reached.nearest_distance, 2e-5, 2e-6);
    EXPECT_NEAR(reached.error, reached.nearest_distance, 1e-7);
    const kt_msgs::IkResult strict = makeIkResult(o, 1e-5, "limb_base");
    EXPECT_EQ(strict.status, within ? kt_msgs::IkResult::NOT_REACHED : kt_msgs::IkResult::UNREACHABLE)
        << strict.message;
    EXPECT_NEAR(strict.nearest_distance, 2e-5, 2e-6);
  }
}

TEST(IkResult, FailureAndRefinementOff) {
  WaypointOutcome failed = outcome(0.0, true);
  failed.failure = "the IK model could not be solved";
  const kt_msgs::IkResult f = makeIkResult(failed, 0.0005, "limb_base");
  EXPECT_EQ(f.status, kt_msgs::IkResult::FAILED);
  EXPECT_NE(f.message.find("could not be solved"), std::string::npos);
  WaypointOutcome raw = outcome(0.003, true);
  raw.model.reset();
  const kt_msgs::IkResult r = makeIkResult(raw, 0.0005, "limb_base");
  EXPECT_FALSE(r.refined);
  EXPECT_FALSE(r.reachable);
  EXPECT_TRUE(std::isnan(r.nearest_distance) && std::isnan(r.model_tip.x));
  EXPECT_EQ(r.status, kt_msgs::IkResult::NOT_REACHED);
}

TEST(IkResult, APreemptedWaypointSaysWhyWithItsNumbers) {
  WaypointOutcome preempted = outcome(0.0001, true);  // within tolerance, yet ended early: PREEMPTED wins
  preempted.preempted = "cancelled";
  const kt_msgs::IkResult p = makeIkResult(preempted, 0.0005, "limb_base");
  EXPECT_EQ(p.status, kt_msgs::IkResult::PREEMPTED);
  EXPECT_EQ(p.message.rfind("cancelled after ", 0), 0u) << p.message;
  EXPECT_NEAR(p.error, 0.0001, 1e-12);
  EXPECT_TRUE(p.reachable);
}

// The exact-IK parameters of kt_inverse_node are validated with the rest (the node refuses to start otherwise).
TEST(IkResult, ARejectedPathSaysWhyWithNothingCommanded) {
  const kt_msgs::IkResult r = makeRejectedResult("too many poses", 42, "limb_base");
  EXPECT_EQ(r.status, kt_msgs::IkResult::REJECTED);
  EXPECT_EQ(r.message, "too many poses");
  EXPECT_EQ(r.header.stamp.toNSec(), 42u);
  EXPECT_EQ(r.header.frame_id, "limb_base");
  EXPECT_EQ(r.steps, 0);
  EXPECT_FALSE(r.refined || r.reachable);
  EXPECT_TRUE(std::isnan(r.goal.x) && std::isnan(r.measured_tip.z) && std::isnan(r.model_tip.y));
  EXPECT_TRUE(std::isnan(r.error) && std::isnan(r.nearest_distance));
  for (double t : r.tension) EXPECT_EQ(t, 0.0);
}

TEST(InverseNodeParameters, ExactIkSettingsAreValidated) {
  EXPECT_FALSE(InverseNodeParameters{}.validate().has_value());
  auto problem = [](const std::function<void(InverseNodeParameters&)>& change) {
    InverseNodeParameters p;
    change(p);
    return p.validate().value_or("");
  };
  EXPECT_NE(problem([](auto& p) { p.feedback.gain = 0.0; }).find("gain"), std::string::npos);
  EXPECT_NE(problem([](auto& p) { p.feedback.max_step = -1.0; }).find("max_step"), std::string::npos);
  EXPECT_NE(problem([](auto& p) { p.model.max_tension = 5.0; }).find("model/max_tension"), std::string::npos);
  EXPECT_NE(problem([](auto& p) { p.model.material.youngs_modulus = -1.0; }).find("IK model"), std::string::npos);
  EXPECT_NE(problem([](auto& p) {
              p.refiner.redundancy = Redundancy::kPretension;
              p.refiner.pretension = 20.0;
            }).find("refinement"),
            std::string::npos);
}

}  // namespace
}  // namespace inverse_node
}  // namespace kt_inverse
