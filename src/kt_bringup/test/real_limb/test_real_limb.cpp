// rostest node of real_limb.test: the whole real-limb path (launch/real_limb.launch) with a simulated limb whose
// Young's modulus is x1.2 the IK model's, seen through a mocap-like tip (1 mm noise per axis, 20 ms delay) and
// load-cell-like tensions: goals the limb reaches (its tips for known tensions) are reached within 2 mm of the TRUE
// tip (kt/sim/limb_state, which nothing in the path reads), with the corrections counted; malformed sensor
// messages are reported on /diagnostics and the good streams still serve.
//   ~sim_limb: the simulated limb's limb file, to compute goals it reaches
//   ~max_error (m): the largest true tip error allowed
//   ~max_commands: the most commands a goal may use (RealLimbFriction.*, real_limb_friction.test)
#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/limb_file.hpp"
#include "kt_cosserat_sim/testing/rostest_support.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <kt_msgs/IkResult.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace {

const ros::Duration kTimeout(60.0);

bool waitFor(const std::function<bool()>& condition, ros::Duration timeout = kTimeout) {
  return kt_cosserat_sim::rostest::waitFor(condition, timeout);
}

Eigen::Vector3d tipOf(const kt_msgs::LimbState& s) {
  return Eigen::Vector3d(s.tip_pose.position.x, s.tip_pose.position.y, s.tip_pose.position.z);
}

class Harness {
 public:
  Harness() {
    ros::NodeHandle nh;
    goal_pub_ = nh.advertise<geometry_msgs::PointStamped>("kt/goal", 10);
    bad_tip_pub_ = nh.advertise<geometry_msgs::PoseStamped>("kt/mocap/tip", 10);
    bad_tension_pub_ = nh.advertise<sensor_msgs::JointState>("kt/tendon_states", 10);
    subs_.push_back(nh.subscribe("kt/ik_result", 100, &Harness::onResult, this));
    subs_.push_back(nh.subscribe("kt/limb_state", 10, &Harness::onAssembled, this));
    subs_.push_back(nh.subscribe("kt/sim/limb_state", 100, &Harness::onTruth, this));
    subs_.push_back(nh.subscribe("/diagnostics", 100, &Harness::onDiagnostics, this));
    subs_.push_back(nh.subscribe("kt/tendon_command", 100, &Harness::onCommand, this));
  }

  // No goal before the whole path runs: the assembler has published a state, the IK node has one (its diagnostics
  // no longer say it has none), the simulator's truth flows and the node listens for goals.
  bool waitForPath() {
    return waitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      return assembled_ > 0 && truth_ && node_has_state_ && goal_pub_.getNumSubscribers() > 0 &&
             subs_[0].getNumPublishers() > 0;
    });
  }

  ros::Time sendGoal(const Eigen::Vector3d& p) {
    geometry_msgs::PointStamped goal;
    goal.header.stamp = ros::Time::now();
    goal.header.frame_id = "limb_base";
    goal.point.x = p.x();
    goal.point.y = p.y();
    goal.point.z = p.z();
    goal_pub_.publish(goal);
    return goal.header.stamp;
  }

  std::optional<kt_msgs::IkResult> resultFor(const ros::Time& stamp) {
    std::optional<kt_msgs::IkResult> found;
    waitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const kt_msgs::IkResult& r : results_) {
        if (r.header.stamp == stamp) found = r;
      }
      return found.has_value();
    });
    return found;
  }

  // The simulator's exact tip under the tensions `T` (its state once it has applied them).
  std::optional<Eigen::Vector3d> trueTip(const boost::array<double, 4>& T) {
    std::optional<Eigen::Vector3d> tip;
    waitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      if (truth_ && std::equal(T.begin(), T.end(), truth_->tension.begin())) tip = tipOf(*truth_);
      return tip.has_value();
    });
    return tip;
  }

  // Every command of the goal stamped `stamp` with the simulator's true tip under it, one a line (a failure's story).
  std::string history(const ros::Time& stamp, const Eigen::Vector3d& goal) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string out;
    for (const kt_msgs::TendonForces& c : commands_) {
      if (c.header.stamp != stamp) continue;
      char line[200];
      std::snprintf(line, sizeof line, "  command (%.4f %.4f %.4f %.4f) N", c.tension[0], c.tension[1], c.tension[2],
                    c.tension[3]);
      out += line;
      for (const kt_msgs::LimbState& t : truths_) {
        if (!std::equal(c.tension.begin(), c.tension.end(), t.tension.begin())) continue;
        std::snprintf(line, sizeof line, ": true tip %.3f mm from the goal", 1e3 * (tipOf(t) - goal).norm());
        out += line;
        break;
      }
      out += "\n";
    }
    return out;
  }

  std::optional<diagnostic_msgs::DiagnosticStatus> assemblerStatus() {
    std::lock_guard<std::mutex> lock(mutex_);
    return assembler_status_;
  }

  // Malformed sensor messages beside the good streams: a JointState without the tendons, a NaN tip, a tip in a
  // frame tf2 does not know. Returns once the assembler's node is connected to both publishers.
  bool sendBadSensorMessages() {
    if (!waitFor([&] { return bad_tip_pub_.getNumSubscribers() > 0 && bad_tension_pub_.getNumSubscribers() > 0; })) {
      return false;
    }
    sensor_msgs::JointState joints;
    joints.header.stamp = ros::Time::now();
    joints.name = {"elbow", "wrist"};
    joints.effort = {1.0, 2.0};
    bad_tension_pub_.publish(joints);
    geometry_msgs::PoseStamped tip;
    tip.header.stamp = ros::Time::now();
    tip.header.frame_id = "world";
    tip.pose.position.x = std::nan("");
    tip.pose.orientation.w = 1.0;
    bad_tip_pub_.publish(tip);
    tip.header.frame_id = "camera";
    tip.pose.position.x = 0.5;
    bad_tip_pub_.publish(tip);
    return true;
  }

  // An assembler report received after `after` that satisfies `condition`.
  bool assemblerReports(const ros::Time& after,
                        const std::function<bool(const diagnostic_msgs::DiagnosticStatus&)>& condition) {
    return waitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& [at, status] : assembler_reports_) {
        if (at > after && condition(status)) return true;
      }
      return false;
    });
  }

 private:
  void onResult(const kt_msgs::IkResult::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    results_.push_back(*msg);
  }
  void onAssembled(const kt_msgs::LimbState::ConstPtr&) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++assembled_;
  }
  void onTruth(const kt_msgs::LimbState::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    truth_ = *msg;
    // One state per new tension set (the republished ones repeat it): a few dozen in the whole test.
    if (truths_.empty() || !std::equal(msg->tension.begin(), msg->tension.end(), truths_.back().tension.begin())) {
      truths_.push_back(*msg);
    }
  }
  void onCommand(const kt_msgs::TendonForces::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    commands_.push_back(*msg);
  }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : msg->status) {
      if (s.name == "/kt_inverse_node: inverse kinematics" && s.message.find("no limb state") == std::string::npos) {
        node_has_state_ = true;
      }
      if (s.name == "/limb_state_assembler: sensor inputs") {
        assembler_status_ = s;
        assembler_reports_.emplace_back(ros::Time::now(), s);
      }
    }
  }

  ros::Publisher goal_pub_, bad_tip_pub_, bad_tension_pub_;
  std::vector<ros::Subscriber> subs_;
  std::mutex mutex_;
  std::vector<kt_msgs::IkResult> results_;
  unsigned long assembled_ = 0;
  std::optional<kt_msgs::LimbState> truth_;
  std::vector<kt_msgs::LimbState> truths_;
  std::vector<kt_msgs::TendonForces> commands_;
  bool node_has_state_ = false;
  std::optional<diagnostic_msgs::DiagnosticStatus> assembler_status_;
  std::vector<std::pair<ros::Time, diagnostic_msgs::DiagnosticStatus>> assembler_reports_;
};

std::unique_ptr<Harness> harness;

// A goal sent and its outcome: the node's result and the simulator's true tip error under its last command (m).
struct Outcome {
  kt_msgs::IkResult result;
  ros::Time stamp;
  double true_error = 0.0;
};

// Sends `goal` and waits for its result and the true tip; a failure (nothing when either never came) otherwise.
std::optional<Outcome> reach(const Eigen::Vector3d& goal) {
  Outcome o;
  o.stamp = harness->sendGoal(goal);
  const std::optional<kt_msgs::IkResult> result = harness->resultFor(o.stamp);
  if (!result) {
    ADD_FAILURE() << "no kt/ik_result for goal " << goal.transpose();
    return std::nullopt;
  }
  o.result = *result;
  const std::optional<Eigen::Vector3d> truth = harness->trueTip(result->tension);
  if (!truth) {
    ADD_FAILURE() << "the simulator never reported the last command's tensions";
    return std::nullopt;
  }
  o.true_error = (*truth - goal).norm();
  std::printf(
      "goal (%.4f %.4f %.4f): %d command(s), %d maneuver(s), measured (averaged) error %.3f mm, true error %.3f mm, "
      "%s\n",
      goal.x(), goal.y(), goal.z(), result->steps, result->maneuvers, 1e3 * result->error, 1e3 * o.true_error,
      result->message.empty() ? "reached" : result->message.c_str());
  return o;
}

TEST(RealLimb, GoalsAreReachedWithinTwoMillimetresOfTheTrueTip) {
  ros::NodeHandle pnh("~");
  std::string sim_limb;
  ASSERT_TRUE(pnh.getParam("sim_limb", sim_limb));
  double max_error = 0.002;
  pnh.getParam("max_error", max_error);
  const kt_cosserat_sim::LimbFile limb = kt_cosserat_sim::readLimbFile(sim_limb);
  const auto solver = kt_cosserat_sim::makeForwardSolver(limb.model, limb.solver, limb.solver_kind);
  ASSERT_TRUE(harness->waitForPath()) << "the real-limb path did not start (assembler state, IK node's state)";

  const std::vector<Eigen::Vector4d> tensions = {{3, 9, 1, 4}, {6, 2, 5, 1}, {1, 1, 8, 3}, {0, 5, 0, 0}, {4, 0, 0, 6},
                                                 {0, 4, 2, 0}, {0, 3, 5, 0}, {5, 0, 1, 4}, {0, 2, 4, 7}};
  double sum = 0.0, max = 0.0;
  int corrections = 0;
  for (const Eigen::Vector4d& T : tensions) {
    const kt_cosserat_sim::RodSolution s = solver->solve(T);
    ASSERT_TRUE(s.converged) << s.message;
    const Eigen::Vector3d goal = s.tipPosition();
    const std::optional<Outcome> o = reach(goal);
    ASSERT_TRUE(o.has_value());
    EXPECT_LE(o->true_error, max_error) << "goal " << goal.transpose() << ":\n" << harness->history(o->stamp, goal);
    sum += o->true_error;
    max = std::max(max, o->true_error);
    corrections += o->result.steps - 1;
  }
  std::printf("true tip error over %zu goals: mean %.3f mm, max %.3f mm; %d corrections (%.2f per goal)\n",
              tensions.size(), 1e3 * sum / tensions.size(), 1e3 * max, corrections,
              static_cast<double>(corrections) / tensions.size());
  const std::optional<diagnostic_msgs::DiagnosticStatus> status = harness->assemblerStatus();
  ASSERT_TRUE(status.has_value()) << "no /diagnostics from limb_state_assembler";
  EXPECT_EQ(status->level, diagnostic_msgs::DiagnosticStatus::OK) << status->message;
}

// A hysteretic limb (real_limb_friction.test: tendon friction 0.2 and Young's modulus x1.2 against the IK model's
// nominal modulus) behind the noisy, late mocap: goals that limb reaches only after other histories (from rest, pull
// to A, release to B: the tip at B is off every tip a single command from rest reaches) are reached within 1 mm of
// the TRUE tip in at most ~max_commands commands, approach maneuvers included (the node refits its IK model to the
// limb on the way, inverse_node.md).
TEST(RealLimbFriction, GoalsOfOtherHistoriesAreReachedWithinOneMillimetreOfTheTrueTip) {
  ros::NodeHandle pnh("~");
  std::string sim_limb;
  ASSERT_TRUE(pnh.getParam("sim_limb", sim_limb));
  double max_error = 0.001;
  pnh.getParam("max_error", max_error);
  int max_commands = 10;
  pnh.getParam("max_commands", max_commands);
  const kt_cosserat_sim::LimbFile limb = kt_cosserat_sim::readLimbFile(sim_limb);
  ASSERT_GT(limb.model.tendon_friction, 0.0) << "a hysteretic limb";
  ASSERT_TRUE(harness->waitForPath()) << "the real-limb path did not start (assembler state, IK node's state)";
  // 20 histories: each tendon pulled to a tension in [0, 8] N, then released to a fraction of it in [0.2, 0.8].
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pulled(0.0, 8.0), kept(0.2, 0.8);
  std::vector<std::pair<Eigen::Vector4d, Eigen::Vector4d>> histories(20);
  for (auto& [pull, release] : histories) {
    for (int i = 0; i < 4; ++i) {
      pull(i) = pulled(rng);
      release(i) = kept(rng) * pull(i);
    }
  }
  int reached = 0;
  for (const auto& [pull, release] : histories) {
    const auto solver = kt_cosserat_sim::makeForwardSolver(limb.model, limb.solver, limb.solver_kind);  // at rest
    ASSERT_TRUE(solver->solve(pull).converged);
    const kt_cosserat_sim::RodSolution s = solver->solve(release);
    ASSERT_TRUE(s.converged) << s.message;
    const std::optional<Outcome> o = reach(s.tipPosition());
    ASSERT_TRUE(o.has_value());
    EXPECT_LE(o->result.steps, max_commands);
    if (o->true_error <= max_error) {
      ++reached;
    } else {
      std::printf("missed:\n%s", harness->history(o->stamp, s.tipPosition()).c_str());
    }
  }
  // The target: at least 95 % (19 of 20), the first goals being where the node's refit of its IK model learns the limb.
  EXPECT_GE(reached, 19) << "goals within " << 1e3 * max_error << " mm of the true tip";
}

// Bad messages are reported (/diagnostics ERROR naming the reason) and leave the path working: a goal afterwards is
// still reached through the good streams.
TEST(RealLimb, MalformedSensorMessagesAreReportedAndTheGoodOnesStillServe) {
  ASSERT_TRUE(harness->waitForPath());
  const ros::Time sent = ros::Time::now();
  ASSERT_TRUE(harness->sendBadSensorMessages());
  EXPECT_TRUE(harness->assemblerReports(sent, [](const diagnostic_msgs::DiagnosticStatus& s) {
    return s.level == diagnostic_msgs::DiagnosticStatus::ERROR &&
           s.message.find("malformed message(s) rejected") != std::string::npos;
  })) << "no /diagnostics ERROR from the assembler for the malformed messages";
  ros::NodeHandle pnh("~");
  std::string sim_limb;
  ASSERT_TRUE(pnh.getParam("sim_limb", sim_limb));
  const kt_cosserat_sim::LimbFile limb = kt_cosserat_sim::readLimbFile(sim_limb);
  const kt_cosserat_sim::RodSolution s =
      kt_cosserat_sim::makeForwardSolver(limb.model, limb.solver, limb.solver_kind)->solve(Eigen::Vector4d(2, 4, 0, 1));
  ASSERT_TRUE(s.converged) << s.message;
  const std::optional<kt_msgs::IkResult> result = harness->resultFor(harness->sendGoal(s.tipPosition()));
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(result->status, kt_msgs::IkResult::REACHED) << result->message;
  const ros::Time after = ros::Time::now();
  EXPECT_TRUE(harness->assemblerReports(after, [](const diagnostic_msgs::DiagnosticStatus& s) {
    return s.level == diagnostic_msgs::DiagnosticStatus::OK;
  })) << "the assembler's reports did not return to OK";
}

}  // namespace

int main(int argc, char** argv) { return kt_cosserat_sim::rostest::runWithHarness(argc, argv, "test_real_limb", harness); }
