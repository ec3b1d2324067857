// rostest node for kt_inverse_node's kt/solve_tip service (inverse_node_solve_tip.test): the answers' tensions put the
// model's tip (an independent forward solve of the IK model, the library's default limb = limb.yaml) on the target,
// the goal policy's rejections, an unreachable target's nearest tip, a passed timeout; and none of it moves the limb:
// no kt/tendon_command, the limb state and the node's counters unchanged, until a goal on kt/goal is commanded.
#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/testing/rostest_support.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PointStamped.h>
#include <gtest/gtest.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/SolveTip.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>

#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace {

const ros::Duration kTimeout(30.0);

class Harness {
 public:
  Harness() {
    ros::NodeHandle nh;
    goal_pub_ = nh.advertise<geometry_msgs::PointStamped>("kt/goal", 10);
    command_sub_ = nh.subscribe("kt/tendon_command", 100, &Harness::onCommand, this);
    state_sub_ = nh.subscribe("kt/limb_state", 100, &Harness::onState, this);
    diagnostics_sub_ = nh.subscribe("/diagnostics", 100, &Harness::onDiagnostics, this);
    client_ = nh.serviceClient<kt_msgs::SolveTip>("kt/solve_tip");
  }

  // The service is up, the node has a limb state, and the first state seen is kept as the limb's at rest.
  bool waitForNode() {
    if (!client_.waitForExistence(kTimeout)) return false;
    return kt_cosserat_sim::rostest::waitFor(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          return first_state_ && diagnostics_ && diagnostics_->message.find("no limb state") == std::string::npos &&
                 command_sub_.getNumPublishers() > 0 && goal_pub_.getNumSubscribers() > 0;
        },
        kTimeout);
  }

  kt_msgs::SolveTip::Response call(kt_msgs::SolveTip::Request request) {
    kt_msgs::SolveTip::Response response;
    EXPECT_TRUE(client_.call(request, response)) << "the service call failed";
    return response;
  }

  void sendGoal(const Eigen::Vector3d& p) {
    geometry_msgs::PointStamped goal;
    goal.header.stamp = ros::Time::now();
    goal.header.frame_id = "limb_base";
    goal.point.x = p.x();
    goal.point.y = p.y();
    goal.point.z = p.z();
    goal_pub_.publish(goal);
  }

  std::size_t commands() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
  }
  kt_msgs::LimbState firstState() {
    std::lock_guard<std::mutex> lock(mutex_);
    return *first_state_;
  }
  kt_msgs::LimbState lastState() {
    std::lock_guard<std::mutex> lock(mutex_);
    return *last_state_;
  }
  // A value of the node's "inverse kinematics" status.
  std::string diagnostic(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& kv : diagnostics_->values)
      if (kv.key == key) return kv.value;
    return "(missing)";
  }
  ros::Time diagnosticsStamp() {
    std::lock_guard<std::mutex> lock(mutex_);
    return diagnostics_stamp_;
  }

 private:
  void onCommand(const kt_msgs::TendonForces::ConstPtr&) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++commands_;
  }
  void onState(const kt_msgs::LimbState::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!first_state_) first_state_ = *msg;
    last_state_ = *msg;
  }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& status : msg->status) {
      const std::string suffix = ": inverse kinematics";
      if (status.name.size() >= suffix.size() &&
          status.name.compare(status.name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        diagnostics_ = status;
        diagnostics_stamp_ = ros::Time::now();
      }
    }
  }

  ros::Publisher goal_pub_;
  ros::Subscriber command_sub_, state_sub_, diagnostics_sub_;
  ros::ServiceClient client_;
  std::mutex mutex_;
  std::size_t commands_ = 0;
  std::optional<kt_msgs::LimbState> first_state_, last_state_;
  std::optional<diagnostic_msgs::DiagnosticStatus> diagnostics_;
  ros::Time diagnostics_stamp_;
};

std::unique_ptr<Harness> harness;

// The IK model's tip (limb.yaml's limb, the library's defaults) for tensions pulled on from rest.
Eigen::Vector3d modelTip(const Eigen::Vector4d& T) {
  const auto solver =
      kt_cosserat_sim::makeForwardSolver(kt_cosserat_sim::LimbModel{}, kt_cosserat_sim::SolverOptions{});
  const kt_cosserat_sim::RodSolution s = solver->solve(T);
  EXPECT_TRUE(s.converged) << s.message;
  return s.tipPosition();
}

kt_msgs::SolveTip::Request request(const Eigen::Vector3d& p, const std::string& frame = "limb_base") {
  kt_msgs::SolveTip::Request r;
  r.target.header.frame_id = frame;
  r.target.point.x = p.x();
  r.target.point.y = p.y();
  r.target.point.z = p.z();
  r.timeout = 10.0;
  return r;
}

Eigen::Vector4d tensions(const kt_msgs::SolveTip::Response& r) {
  return Eigen::Vector4d(r.tension[0], r.tension[1], r.tension[2], r.tension[3]);
}

TEST(SolveTip, AnswersPutTheModelTipOnTheTargetAndNothingMovesTheLimb) {
  ASSERT_TRUE(harness->waitForNode());
  const std::size_t commands_before = harness->commands();
  const Eigen::Vector3d target = modelTip(Eigen::Vector4d(3, 9, 1, 4));

  // From the measured state (the limb at rest), and from a seed.
  for (const bool use_seed : {false, true}) {
    kt_msgs::SolveTip::Request r = request(target);
    r.use_seed = use_seed;
    r.seed_tension = {0.5, 0.5, 0.5, 0.5};
    const kt_msgs::SolveTip::Response answer = harness->call(r);
    ASSERT_EQ(answer.status, kt_msgs::SolveTip::Response::REACHED) << answer.message;
    EXPECT_TRUE(answer.reachable);
    EXPECT_EQ(answer.commands, 1);
    ASSERT_EQ(answer.plan.size(), 4u);
    EXPECT_LT((modelTip(tensions(answer)) - target).norm(), 1e-5) << "use_seed " << use_seed;
    EXPECT_LT(answer.nearest_distance, 1e-5);
  }

  // The redundancy option: another answer that reaches as well.
  kt_msgs::SolveTip::Request pretension = request(target);
  pretension.redundancy = "pretension=2";
  const kt_msgs::SolveTip::Response pretensioned = harness->call(pretension);
  ASSERT_EQ(pretensioned.status, kt_msgs::SolveTip::Response::REACHED) << pretensioned.message;
  EXPECT_LT((modelTip(tensions(pretensioned)) - target).norm(), 1e-5);
  EXPECT_GT(tensions(pretensioned).sum(), tensions(harness->call(request(target))).sum() + 0.1);

  // Beyond the straight limb's tip: the nearest reachable tip and its tensions.
  const Eigen::Vector3d rest = modelTip(Eigen::Vector4d::Zero());
  const kt_msgs::SolveTip::Response far = harness->call(request(1.2 * rest));
  EXPECT_EQ(far.status, kt_msgs::SolveTip::Response::UNREACHABLE) << far.message;
  EXPECT_FALSE(far.reachable);
  EXPECT_NEAR(far.nearest_distance, 0.2 * rest.norm(), 1e-4);
  EXPECT_TRUE(tensions(far).allFinite());

  // Refused before solving: the goal policy (no transform, no frame, not finite, beyond max_goal_distance), a bad
  // option or seed; a passed timeout fails.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<kt_msgs::SolveTip::Request> rejected = {request(target, "no_such_frame"), request(target, ""),
                                                      request(Eigen::Vector3d(nan, 0, 0)),
                                                      request(Eigen::Vector3d(1e38, 0, 0))};
  rejected.push_back(request(target));
  rejected.back().redundancy = "bogus";
  rejected.push_back(request(target));
  rejected.back().use_seed = true;
  rejected.back().seed_tension = {0, 0, -1, 0};
  rejected.push_back(request(target));
  rejected.back().timeout = -1;
  for (const kt_msgs::SolveTip::Request& r : rejected) {
    const kt_msgs::SolveTip::Response answer = harness->call(r);
    EXPECT_EQ(answer.status, kt_msgs::SolveTip::Response::REJECTED)
        << r.target.header.frame_id << " " << r.target.point.x << ": " << answer.message;
    EXPECT_FALSE(answer.message.empty());
  }
  kt_msgs::SolveTip::Request hurried = request(target);
  hurried.timeout = 1e-9;
  const kt_msgs::SolveTip::Response timed_out = harness->call(hurried);
  EXPECT_EQ(timed_out.status, kt_msgs::SolveTip::Response::FAILED) << timed_out.message;
  EXPECT_NE(timed_out.message.find("timeout"), std::string::npos) << timed_out.message;

  // Nothing was commanded, the limb did not move, the node counted no goal (a diagnostics report made after the
  // calls says so).
  const ros::Time calls_done = ros::Time::now();
  ASSERT_TRUE(kt_cosserat_sim::rostest::waitFor([&] { return harness->diagnosticsStamp() > calls_done + ros::Duration(0.1); },
                                        kTimeout));
  EXPECT_EQ(harness->commands(), commands_before);
  const kt_msgs::LimbState first = harness->firstState(), last = harness->lastState();
  EXPECT_NEAR(last.tip_pose.position.x, first.tip_pose.position.x, 1e-9);
  EXPECT_NEAR(last.tip_pose.position.y, first.tip_pose.position.y, 1e-9);
  EXPECT_NEAR(last.tip_pose.position.z, first.tip_pose.position.z, 1e-9);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(last.tension[i], first.tension[i]);
  EXPECT_EQ(harness->diagnostic("received_goals"), "0");
  EXPECT_EQ(harness->diagnostic("commanded_waypoints"), "0");
  EXPECT_EQ(harness->diagnostic("queued_goals"), "0");

  // The command subscription works: a goal on kt/goal is commanded, and the limb moves to it.
  harness->sendGoal(target);
  EXPECT_TRUE(kt_cosserat_sim::rostest::waitFor([&] { return harness->commands() > commands_before; }, kTimeout));
  EXPECT_TRUE(kt_cosserat_sim::rostest::waitFor(
      [&] {
        const kt_msgs::LimbState s = harness->lastState();
        const Eigen::Vector3d tip(s.tip_pose.position.x, s.tip_pose.position.y, s.tip_pose.position.z);
        return (tip - target).norm() < 1e-3;
      },
      kTimeout));
}

}  // namespace

int main(int argc, char** argv) { return kt_cosserat_sim::rostest::runWithHarness(argc, argv, "test_solve_tip", harness); }
