// Library results to LimbState / PoseStamped / TransformStamped, without a master.
#include "limb_state_conversions.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"

#include <gtest/gtest.h>

using namespace kt_cosserat_sim;
using namespace kt_cosserat_sim::limb_sim;

namespace {

RodSolution solved(const Tensions& T) {
  auto solver = makeForwardSolver(LimbModel{}, SolverOptions{});
  return solver->solve(T);
}

std_msgs::Header header(const char* frame) {
  std_msgs::Header h;
  h.frame_id = frame;
  h.stamp = ros::Time(12, 345);
  return h;
}

}  // namespace

TEST(LimbStateConversions, MessageFrameIsTheBaseFrameAtRest) {
  const RodSolution rest = solved(Tensions::Zero());
  ASSERT_TRUE(rest.converged) << rest.message;
  const Eigen::Isometry3d tip = tipTransform(rest);
  EXPECT_TRUE(tip.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12)) << tip.linear();
  EXPECT_NEAR(tip.translation().x(), 0.6, 1e-12);
  // x of the message frame is the rod axis d3, y is d1 and z is d2.
  const Eigen::Matrix3d R = rest.tipOrientation();
  const Eigen::Matrix3d F = messageFrame(R);
  EXPECT_TRUE(F.col(0).isApprox(R.col(2)));
  EXPECT_TRUE(F.col(1).isApprox(R.col(0)));
  EXPECT_TRUE(F.col(2).isApprox(R.col(1)));
}

TEST(LimbStateConversions, StateCarriesTheSolution) {
  Tensions T;
  T << 3.0, 0.5, 0.0, 1.25;
  const RodSolution shape = solved(T);
  ASSERT_TRUE(shape.converged) << shape.message;
  const kt_msgs::LimbState state = toLimbState(shape, shape, header("limb_base"));
  EXPECT_EQ(state.header.frame_id, "limb_base");
  EXPECT_EQ(state.header.stamp, ros::Time(12, 345));
  for (int i = 0; i < kTendonCount; ++i) EXPECT_EQ(state.tension[i], T(i));
  ASSERT_EQ(state.backbone.size(), shape.p.size());
  for (std::size_t k = 0; k < shape.p.size(); ++k) {
    EXPECT_EQ(state.backbone[k].x, shape.p[k].x());
    EXPECT_EQ(state.backbone[k].y, shape.p[k].y());
    EXPECT_EQ(state.backbone[k].z, shape.p[k].z());
  }
  EXPECT_EQ(state.tip_pose.position.x, shape.tipPosition().x());
  EXPECT_EQ(state.tip_pose.position.y, shape.tipPosition().y());
  EXPECT_EQ(state.tip_pose.position.z, shape.tipPosition().z());
  const Eigen::Isometry3d round_trip = toIsometry(state.tip_pose);
  EXPECT_TRUE(round_trip.linear().isApprox(messageFrame(shape.tipOrientation()), 1e-12));
  EXPECT_GE(state.tip_pose.orientation.w, 0.0);
  EXPECT_TRUE(state.converged);
  EXPECT_EQ(state.iterations, shape.iterations);
  EXPECT_EQ(state.residual, shape.residual);
  EXPECT_TRUE(state.message.empty());
}

TEST(LimbStateConversions, FailedAttemptKeepsTheShapeAndReportsTheFailure) {
  Tensions T;
  T << 2.0, 0.0, 0.0, 0.0;
  const RodSolution shape = solved(T);
  RodSolution attempt;
  attempt.status = SolveStatus::kExtensibleLawInvalid;
  attempt.converged = false;
  attempt.iterations = 7;
  attempt.residual = 0.5;
  attempt.message = "extensible law out of range";
  attempt.tensions << 10.0, 10.0, 10.0, 10.0;
  const kt_msgs::LimbState state = toLimbState(shape, attempt, header("limb_base"));
  EXPECT_FALSE(state.converged);
  EXPECT_EQ(state.iterations, 7);
  EXPECT_EQ(state.residual, 0.5);
  EXPECT_EQ(state.message, "extensible law out of range");
  for (int i = 0; i < kTendonCount; ++i) EXPECT_EQ(state.tension[i], 10.0);
  ASSERT_EQ(state.backbone.size(), shape.p.size());
  EXPECT_EQ(state.tip_pose.position.y, shape.tipPosition().y());
}

TEST(LimbStateConversions, TipPoseAndTransformMatchTheState) {
  Tensions T;
  T << 0.0, 4.0, 0.0, 0.0;
  const RodSolution shape = solved(T);
  const kt_msgs::LimbState state = toLimbState(shape, shape, header("limb_base"));
  const geometry_msgs::PoseStamped pose = toTipPose(state);
  EXPECT_EQ(pose.header.frame_id, "limb_base");
  EXPECT_EQ(pose.header.stamp, state.header.stamp);
  EXPECT_EQ(pose.pose, state.tip_pose);

  const geometry_msgs::TransformStamped tf = toTransform(toIsometry(state.tip_pose), state.header, "limb_tip");
  EXPECT_EQ(tf.header.frame_id, "limb_base");
  EXPECT_EQ(tf.child_frame_id, "limb_tip");
  EXPECT_NEAR(tf.transform.translation.x, state.tip_pose.position.x, 1e-15);
  EXPECT_NEAR(tf.transform.translation.y, state.tip_pose.position.y, 1e-15);
  EXPECT_NEAR(tf.transform.translation.z, state.tip_pose.position.z, 1e-15);
  EXPECT_NEAR(tf.transform.rotation.w, state.tip_pose.orientation.w, 1e-15);
  EXPECT_NEAR(tf.transform.rotation.x, state.tip_pose.orientation.x, 1e-15);
  EXPECT_NEAR(tf.transform.rotation.y, state.tip_pose.orientation.y, 1e-15);
  EXPECT_NEAR(tf.transform.rotation.z, state.tip_pose.orientation.z, 1e-15);
  // Pulling tendon 2 (on +z) bends the tip toward +z.
  EXPECT_GT(state.tip_pose.position.z, 0.01);
}

TEST(LimbStateConversions, TendonForcesToTensions) {
  kt_msgs::TendonForces msg;
  msg.tension = {1.0, 2.0, 3.0, 4.0};
  const Tensions T = toTensions(msg);
  EXPECT_EQ(T(0), 1.0);
  EXPECT_EQ(T(3), 4.0);
}
