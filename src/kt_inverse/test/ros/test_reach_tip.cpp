// rostest node for kt_inverse_node's ReachTip action (reach_tip.test with limb_sim_node, reach_tip_no_state.test
// without a limb): a goal reached with feedback, an unreachable one, preemption by a newer action goal and by a
// kt/goal, a cancel, refused goals (NaN, an unknown frame, a bad redundancy) each followed by a goal that is reached,
// goals before the first limb state answered REJECTED (action and kt/ik_result), and the kt_reach client's output and
// exit status. Every action goal must get a result; the status is the action's and the node's kt/ik_result's.
#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/testing/rostest_support.hpp"

#include <actionlib/client/simple_action_client.h>
#include <geometry_msgs/PointStamped.h>
#include <gtest/gtest.h>
#include <kt_msgs/IkResult.h>
#include <kt_msgs/ReachTipAction.h>
#include <ros/ros.h>

#include <Eigen/Core>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace {

using Client = actionlib::SimpleActionClient<kt_msgs::ReachTipAction>;
using State = actionlib::SimpleClientGoalState;
const ros::Duration kTimeout(60.0);

class Harness {
 public:
  Harness() : client_("kt/reach_tip", false) {
    ros::NodeHandle nh;
    goal_pub_ = nh.advertise<geometry_msgs::PointStamped>("kt/goal", 10);
    result_sub_ = nh.subscribe("kt/ik_result", 100, &Harness::onResult, this);
    // The feedback topic itself: the client drops feedback that arrives after its goal's result (another topic).
    feedback_sub_ = nh.subscribe("kt/reach_tip/feedback", 100, &Harness::onFeedback, this);
  }

  bool waitFor(const std::function<bool()>& condition, ros::Duration timeout = kTimeout) {
    return kt_cosserat_sim::rostest::waitFor(condition, timeout);
  }
  bool serverUp() {
    return client_.waitForServer(kTimeout) && waitFor([&] { return result_sub_.getNumPublishers(); });
  }

  // Sends a goal; the feedback on the action's topic is collected until the next send.
  void send(const kt_msgs::ReachTipGoal& goal) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      feedback_.clear();
    }
    client_.sendGoal(goal);
  }
  // The result of the goal sent last, or nothing within the timeout.
  std::optional<kt_msgs::ReachTipResult> result() {
    if (!client_.waitForResult(kTimeout)) return std::nullopt;
    return *client_.getResult();
  }
  State state() const { return client_.getState(); }
  Client& client() { return client_; }
  std::vector<kt_msgs::ReachTipFeedback> feedback() {
    std::lock_guard<std::mutex> lock(mutex_);
    return feedback_;
  }

  void sendTopicGoal(const Eigen::Vector3d& p) {
    geometry_msgs::PointStamped goal;
    goal.header.stamp = ros::Time::now();
    goal.header.frame_id = "limb_base";
    goal.point.x = p.x();
    goal.point.y = p.y();
    goal.point.z = p.z();
    goal_pub_.publish(goal);
  }
  // The first kt/ik_result stamped `stamp` with status `status`, within the timeout.
  std::optional<kt_msgs::IkResult> ikResult(const ros::Time& stamp, unsigned status) {
    std::optional<kt_msgs::IkResult> found;
    waitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const kt_msgs::IkResult& r : results_)
        if (r.header.stamp == stamp && r.status == status) found = r;
      return found.has_value();
    });
    return found;
  }

 private:
  void onFeedback(const kt_msgs::ReachTipActionFeedback::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    feedback_.push_back(msg->feedback);
  }
  void onResult(const kt_msgs::IkResult::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    results_.push_back(*msg);
  }

  Client client_;
  ros::Publisher goal_pub_;
  ros::Subscriber result_sub_, feedback_sub_;
  std::mutex mutex_;
  std::vector<kt_msgs::ReachTipFeedback> feedback_;
  std::vector<kt_msgs::IkResult> results_;
};

std::unique_ptr<Harness> harness;

// The simulated limb's tip for tensions T (N): a goal it reaches.
Eigen::Vector3d limbTip(const Eigen::Vector4d& T) {
  const auto solver =
      kt_cosserat_sim::makeForwardSolver(kt_cosserat_sim::LimbModel{}, kt_cosserat_sim::SolverOptions{});
  const kt_cosserat_sim::RodSolution s = solver->solve(T);
  EXPECT_TRUE(s.converged) << s.message;
  return s.tipPosition();
}

kt_msgs::ReachTipGoal goalAt(const Eigen::Vector3d& p, const std::string& frame = "limb_base") {
  kt_msgs::ReachTipGoal goal;
  goal.target.header.stamp = ros::Time::now();
  goal.target.header.frame_id = frame;
  goal.target.point.x = p.x();
  goal.target.point.y = p.y();
  goal.target.point.z = p.z();
  return goal;
}

// A goal that keeps correcting for 1000 commands (a tolerance no measurement meets): it runs until preempted.
kt_msgs::ReachTipGoal endlessGoal() {
  kt_msgs::ReachTipGoal goal = goalAt(limbTip(Eigen::Vector4d(2, 6, 0, 1)));
  goal.tolerance = 1e-15;
  goal.max_commands = 1000;
  return goal;
}

void expectReached(const Eigen::Vector3d& target, double tolerance = 0.0005) {
  kt_msgs::ReachTipGoal goal = goalAt(target);
  goal.tolerance = tolerance;
  harness->send(goal);
  const std::optional<kt_msgs::ReachTipResult> r = harness->result();
  ASSERT_TRUE(r) << "no result";
  EXPECT_EQ(harness->state(), State::SUCCEEDED);
  EXPECT_EQ(r->status, kt_msgs::ReachTipResult::REACHED) << r->message;
  EXPECT_LE(r->error, tolerance);
  const Eigen::Vector3d tip(r->final_tip.x, r->final_tip.y, r->final_tip.z);
  EXPECT_NEAR((tip - target).norm(), r->error, 1e-12);
  EXPECT_TRUE(r->reachable);
  EXPECT_GE(r->commands, 1);
  // Published before the result: it comes.
  EXPECT_TRUE(harness->waitFor([] { return !harness->feedback().empty(); })) << "no feedback";
  // The same numbers on kt/ik_result.
  const std::optional<kt_msgs::IkResult> ik = harness->ikResult(goal.target.header.stamp, kt_msgs::IkResult::REACHED);
  ASSERT_TRUE(ik) << "no kt/ik_result REACHED for the action goal";
  EXPECT_EQ(ik->error, r->error);
  EXPECT_EQ(ik->steps, r->commands);
}

// The last goal sent ends REJECTED, nothing commanded, with `reason` in its message.
void expectRejected(const kt_msgs::ReachTipGoal& goal, const std::string& reason) {
  harness->send(goal);
  const std::optional<kt_msgs::ReachTipResult> r = harness->result();
  ASSERT_TRUE(r) << "no result for a refused goal";
  EXPECT_EQ(harness->state(), State::ABORTED);
  EXPECT_EQ(r->status, kt_msgs::ReachTipResult::REJECTED) << r->message;
  EXPECT_NE(r->message.find(reason), std::string::npos) << r->message;
  EXPECT_EQ(r->commands, 0);
  EXPECT_TRUE(harness->ikResult(goal.target.header.stamp, kt_msgs::IkResult::REJECTED)) << "no kt/ik_result REJECTED";
}

TEST(ReachTip, AReachableGoalIsReachedWithFeedback) {
  ASSERT_TRUE(harness->serverUp());
  const Eigen::Vector3d target = limbTip(Eigen::Vector4d(3, 9, 1, 4));
  expectReached(target);
  const std::vector<kt_msgs::ReachTipFeedback> feedback = harness->feedback();
  ASSERT_FALSE(feedback.empty());
  EXPECT_EQ(feedback.front().commands, 1);
  EXPECT_TRUE(std::isfinite(feedback.back().error));
}

TEST(ReachTip, AGoalNoTensionsReachIsUnreachableWithTheNearestDistance) {
  ASSERT_TRUE(harness->serverUp());
  kt_msgs::ReachTipGoal goal = goalAt(Eigen::Vector3d(-0.3, 0.0, 0.0));  // behind the base: far from any tip
  goal.max_commands = 2;
  harness->send(goal);
  const std::optional<kt_msgs::ReachTipResult> r = harness->result();
  ASSERT_TRUE(r);
  EXPECT_EQ(harness->state(), State::ABORTED);
  EXPECT_EQ(r->status, kt_msgs::ReachTipResult::UNREACHABLE) << r->message;
  EXPECT_FALSE(r->reachable);
  EXPECT_GT(r->nearest_distance, 0.1);
  EXPECT_GE(r->error, r->nearest_distance - 1e-3);
  EXPECT_GE(r->commands, 1);
  EXPECT_LE(r->commands, 2);
}

TEST(ReachTip, ANewerGoalPreemptsTheRunningOne) {
  ASSERT_TRUE(harness->serverUp());
  Client second("kt/reach_tip", false);
  ASSERT_TRUE(second.waitForServer(kTimeout));
  harness->send(endlessGoal());
  ASSERT_TRUE(harness->waitFor([] { return harness->feedback().size() >= 2; })) << "the first goal does not run";
  const Eigen::Vector3d target = limbTip(Eigen::Vector4d(1, 0, 6, 2));
  kt_msgs::ReachTipGoal goal = goalAt(target);
  goal.tolerance = 0.0005;
  second.sendGoal(goal);
  const std::optional<kt_msgs::ReachTipResult> first = harness->result();
  ASSERT_TRUE(first);
  EXPECT_EQ(harness->state(), State::PREEMPTED);
  EXPECT_EQ(first->status, kt_msgs::ReachTipResult::PREEMPTED) << first->message;
  EXPECT_NE(first->message.find("newer reach_tip goal"), std::string::npos) << first->message;
  EXPECT_GE(first->commands, 2);
  ASSERT_TRUE(second.waitForResult(kTimeout));
  EXPECT_EQ(second.getResult()->status, kt_msgs::ReachTipResult::REACHED) << second.getResult()->message;
}

TEST(ReachTip, ACancelEndsTheGoalPreempted) {
  ASSERT_TRUE(harness->serverUp());
  const kt_msgs::ReachTipGoal goal = endlessGoal();
  harness->send(goal);
  ASSERT_TRUE(harness->waitFor([] { return harness->feedback().size() >= 2; }));
  harness->client().cancelGoal();
  const std::optional<kt_msgs::ReachTipResult> r = harness->result();
  ASSERT_TRUE(r);
  EXPECT_EQ(harness->state(), State::PREEMPTED);
  EXPECT_EQ(r->status, kt_msgs::ReachTipResult::PREEMPTED) << r->message;
  EXPECT_EQ(r->message.rfind("cancelled", 0), 0u) << r->message;
  EXPECT_GE(r->commands, 2);
  EXPECT_TRUE(harness->ikResult(goal.target.header.stamp, kt_msgs::IkResult::PREEMPTED));
  expectReached(limbTip(Eigen::Vector4d(0, 3, 0, 0)));  // the node serves the next goal as usual
}

TEST(ReachTip, AGoalOnTheTopicPreemptsTheActionGoal) {
  ASSERT_TRUE(harness->serverUp());
  harness->send(endlessGoal());
  ASSERT_TRUE(harness->waitFor([] { return harness->feedback().size() >= 2; }));
  harness->sendTopicGoal(limbTip(Eigen::Vector4d(4, 0, 0, 1)));
  const std::optional<kt_msgs::ReachTipResult> r = harness->result();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, kt_msgs::ReachTipResult::PREEMPTED) << r->message;
  EXPECT_NE(r->message.find("kt/goal"), std::string::npos) << r->message;
}

TEST(ReachTip, RefusedGoalsAreRejectedAndTheNextIsReached) {
  ASSERT_TRUE(harness->serverUp());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expectRejected(goalAt(Eigen::Vector3d(nan, 0.1, 0.1)), "not finite");
  expectRejected(goalAt(Eigen::Vector3d(0.2, 0.1, 0.1), "no_such_frame"), "no transform");
  expectRejected(goalAt(Eigen::Vector3d(1e38, 0.0, 0.0)), "max_goal_distance");
  kt_msgs::ReachTipGoal bad = goalAt(limbTip(Eigen::Vector4d(3, 9, 1, 4)));
  bad.redundancy = "stiffest";
  expectRejected(bad, "redundancy");
  bad.redundancy = "";
  bad.tolerance = -1.0;
  expectRejected(bad, "tolerance");
  expectReached(limbTip(Eigen::Vector4d(3, 9, 1, 4)));
}

TEST(ReachTip, AGoalsOwnRedundancyIsUsed) {
  ASSERT_TRUE(harness->serverUp());
  const Eigen::Vector3d target = limbTip(Eigen::Vector4d(3, 9, 1, 4));
  kt_msgs::ReachTipGoal goal = goalAt(target);
  goal.tolerance = 0.0005;
  goal.redundancy = "pretension=2";
  harness->send(goal);
  const std::optional<kt_msgs::ReachTipResult> r = harness->result();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, kt_msgs::ReachTipResult::REACHED) << r->message;
  // The slack tendon of each pair held at 2 N (the node's min_tension leaves it at 0).
  EXPECT_NEAR(std::min(r->tension[0], r->tension[2]), 2.0, 0.05);
  EXPECT_NEAR(std::min(r->tension[1], r->tension[3]), 2.0, 0.05);
  // The next goal (another target: a repeated one continues correcting from the last command) has the node's.
  harness->send(goalAt(limbTip(Eigen::Vector4d(2, 8, 0, 3))));
  const std::optional<kt_msgs::ReachTipResult> plain = harness->result();
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->status, kt_msgs::ReachTipResult::REACHED) << plain->message;
  // min_tension: a tendon slack (the tip fixes all but about one degree of freedom of the four tensions).
  EXPECT_LT(*std::min_element(plain->tension.begin(), plain->tension.end()), 0.5);
}

// Before the first limb state (reach_tip_no_state.test): action goals and kt/goal goals are answered REJECTED.
TEST(ReachTipNoState, GoalsBeforeTheFirstLimbStateAreRejected) {
  ASSERT_TRUE(harness->serverUp());
  expectRejected(goalAt(Eigen::Vector3d(0.2, 0.07, 0.18)), "no limb state");
  ros::Duration(0.5).sleep();  // the node's subscription to the harness's kt/goal
  const ros::Time stamp = ros::Time::now();
  geometry_msgs::PointStamped goal;
  goal.header.stamp = stamp;
  goal.header.frame_id = "limb_base";
  goal.point.x = 0.2;
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<geometry_msgs::PointStamped>("kt/goal", 1, true);
  pub.publish(goal);
  const std::optional<kt_msgs::IkResult> r = harness->ikResult(stamp, kt_msgs::IkResult::REJECTED);
  ASSERT_TRUE(r) << "no kt/ik_result for a kt/goal before the first limb state";
  EXPECT_NE(r->message.find("no limb state"), std::string::npos) << r->message;
}

// kt_reach as a user runs it: its output and exit status.
struct CliRun {
  int status = -1;
  std::string output;
};

CliRun kt_reach(const std::string& args) {
  CliRun run;
  FILE* pipe = ::popen((std::string(KT_REACH_BINARY) + " " + args + " 2>&1").c_str(), "r");
  if (!pipe) return run;
  std::array<char, 512> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe)) run.output += buffer.data();
  const int status = ::pclose(pipe);
  run.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

std::string coordinates(const Eigen::Vector3d& p) {
  char text[128];
  std::snprintf(text, sizeof text, "%.9f %.9f %.9f", p.x(), p.y(), p.z());
  return text;
}

TEST(ReachTipCli, ExitStatusAndOutputSayTheResult) {
  ASSERT_TRUE(harness->serverUp());
  CliRun run = kt_reach(coordinates(limbTip(Eigen::Vector4d(3, 9, 1, 4))) + " --tolerance 0.0005 --timeout 60");
  EXPECT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("feedback: commands 1,"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("status: REACHED"), std::string::npos) << run.output;
  run = kt_reach("-0.3 0 0 --max-commands 1");
  EXPECT_EQ(run.status, 3) << run.output;
  EXPECT_NE(run.output.find("status: UNREACHABLE"), std::string::npos) << run.output;
  run = kt_reach("0.2 0.1 0.1 --frame no_such_frame");
  EXPECT_EQ(run.status, 6) << run.output;
  EXPECT_NE(run.output.find("status: REJECTED"), std::string::npos) << run.output;
  for (const char* bad : {"0.2 0.1", "0.2 0.1 nan", "0.2 0.1 0.1 --tolerance", "0.2 0.1 0.1 --max-commands -1",
                          "0.2 0.1 0.1 --timeout 0", "0.2 0.1 0.1 --bogus 1"}) {
    run = kt_reach(bad);
    EXPECT_EQ(run.status, 2) << bad << ": " << run.output;
    EXPECT_NE(run.output.find("usage: kt_reach"), std::string::npos) << run.output;
  }
}

TEST(ReachTipCli, NoServerIsATimeout) {
  const CliRun run = kt_reach("0.2 0.1 0.1 --timeout 1 __ns:=/nowhere");
  EXPECT_EQ(run.status, 8) << run.output;
  EXPECT_NE(run.output.find("no action server"), std::string::npos) << run.output;
}

}  // namespace

int main(int argc, char** argv) { return kt_cosserat_sim::rostest::runWithHarness(argc, argv, "test_reach_tip", harness); }
