// rostest node for kt_inverse_node (see the *.test files beside it, which pick the tests with --gtest_filter):
// goals in, one tendon command per goal with the goal's stamp, and the simulated limb's tip close to reachable
// goals (also in the moving frame limb_tip); rejections, an absurd goal that must not degrade the goals after it,
// paths (taken whole, an overlong one refused with a kt/ik_result), reset, a goal flood and its accounting,
// limb_sim_node killed and respawned, the node without a limb state, and the node's start-up as a child process (a
// model file that is not a regular file, a value where a dictionary of parameters belongs, SIGINT).
#include "kt_inverse/tension_predictor.hpp"
#include "kt_cosserat_sim/testing/rostest_support.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PointStamped.h>
#include <gtest/gtest.h>
#include <kt_msgs/IkResult.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <nav_msgs/Path.h>
#include <ros/master.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <ros/xmlrpc_manager.h>
#include <std_srvs/Trigger.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <Eigen/Core>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

const ros::Duration kTimeout(20.0);
constexpr double kReachTolerance = 0.02;  // m
constexpr const char* kDiagnosticName = "/kt_inverse_node: inverse kinematics";

// Tips of the simulated limb (kt_forward, default flags) for real tensions: "3 9 1 4", "6 2 5 1", "1 1 8 3".
const Eigen::Vector3d kReachable[] = {
    {0.212509, 0.070823, 0.177035}, {0.540994, 0.123904, 0.123913}, {0.197081, -0.181597, -0.051888}};

struct Received {
  kt_msgs::TendonForces msg;
  ros::Time at;
};

class Harness {
 public:
  Harness() : tf_listener_(tf_buffer_) {
    ros::NodeHandle nh;
    goal_pub_ = nh.advertise<geometry_msgs::PointStamped>("kt/goal", 1000);
    path_pub_ = nh.advertise<nav_msgs::Path>("kt/goal_path", 10);
    state_pub_ = nh.advertise<kt_msgs::LimbState>("kt/limb_state", 10);
    command_sub_ = nh.subscribe("kt/tendon_command", 1000, &Harness::onCommand, this);
    state_sub_ = nh.subscribe("kt/limb_state", 100, &Harness::onState, this);
    diagnostics_sub_ = nh.subscribe("/diagnostics", 100, &Harness::onDiagnostics, this);
    result_sub_ = nh.subscribe("kt/ik_result", 1000, &Harness::onResult, this);
  }

  bool waitFor(const std::function<bool()>& condition, ros::Duration timeout = kTimeout) {
    return kt_cosserat_sim::rostest::waitFor(condition, timeout);
  }

  // The node is subscribed and publishing; with `with_limb`, a limb state has arrived at the node too (its
  // diagnostics no longer say it has none: this test's own subscriber can get a state before the node's does, and a
  // goal before it would be rejected).
  bool waitForNode(bool with_limb = true) {
    return waitFor([&] {
      if (goal_pub_.getNumSubscribers() == 0 || command_sub_.getNumPublishers() == 0) return false;
      if (!with_limb) return true;
      const std::optional<diagnostic_msgs::DiagnosticStatus> d = lastDiagnostics();
      return latestState().has_value() && d && d->message.find("no limb state") == std::string::npos;
    });
  }

  // A unique stamp per goal, so that commands can be matched to goals.
  ros::Time sendGoal(const Eigen::Vector3d& p, const std::string& frame) {
    geometry_msgs::PointStamped goal;
    goal.header.stamp = nextStamp();
    goal.header.frame_id = frame;
    goal.point.x = p.x();
    goal.point.y = p.y();
    goal.point.z = p.z();
    goal_pub_.publish(goal);
    return goal.header.stamp;
  }

  ros::Time nextStamp() {
    std::lock_guard<std::mutex> lock(mutex_);
    ros::Time t = ros::Time::now();
    if (t <= last_stamp_) t = last_stamp_ + ros::Duration(0, 1);
    last_stamp_ = t;
    return t;
  }

  // Returns the path's stamp (its header's).
  ros::Time sendPath(const std::vector<Eigen::Vector3d>& points, const std::vector<ros::Time>& stamps) {
    nav_msgs::Path path;
    path.header.frame_id = "limb_base";
    path.header.stamp = nextStamp();
    for (std::size_t i = 0; i < points.size(); ++i) {
      geometry_msgs::PoseStamped pose;
      pose.header.stamp = stamps[i];
      pose.header.frame_id = "limb_base";
      pose.pose.position.x = points[i].x();
      pose.pose.position.y = points[i].y();
      pose.pose.position.z = points[i].z();
      pose.pose.orientation.w = 1.0;
      path.poses.push_back(pose);
    }
    path_pub_.publish(path);
    return path.header.stamp;
  }

  std::optional<kt_msgs::IkResult> resultWithStamp(const ros::Time& stamp, ros::Duration timeout = kTimeout) {
    std::optional<kt_msgs::IkResult> found;
    waitFor(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          for (const kt_msgs::IkResult& r : results_) {
            if (r.header.stamp == stamp) found = r;
          }
          return found.has_value();
        },
        timeout);
    return found;
  }

  std::optional<Received> commandWithStamp(const ros::Time& stamp, ros::Duration timeout = kTimeout) {
    std::optional<Received> found;
    waitFor(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          for (const Received& r : commands_) {
            if (r.msg.header.stamp == stamp) found = r;
          }
          return found.has_value();
        },
        timeout);
    return found;
  }

  // The first limb state that shows the command applied (the simulator echoes the tensions it solved for).
  std::optional<kt_msgs::LimbState> stateAfter(const kt_msgs::TendonForces& command) {
    std::optional<kt_msgs::LimbState> found;
    waitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const kt_msgs::LimbState& s : states_) {
        bool same = true;
        for (int i = 0; i < 4; ++i) same = same && std::abs(s.tension[i] - command.tension[i]) < 1e-9;
        if (same) found = s;
      }
      return found.has_value();
    });
    return found;
  }

  std::size_t commandCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_.size();
  }
  std::vector<Received> commands() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
  }
  std::optional<kt_msgs::LimbState> latestState() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (states_.empty()) return std::nullopt;
    return states_.back();
  }
  std::size_t diagnosticsCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return diagnostics_count_;
  }
  std::optional<diagnostic_msgs::DiagnosticStatus> lastDiagnostics() {
    std::lock_guard<std::mutex> lock(mutex_);
    return diagnostics_;
  }
  // Every report received, in order.
  std::vector<diagnostic_msgs::DiagnosticStatus> diagnosticsHistory() {
    std::lock_guard<std::mutex> lock(mutex_);
    return diagnostics_history_;
  }
  // The value of `key` in the last diagnostics, or NaN.
  double diagnosticsValue(const std::string& key) { return valueOf(lastDiagnostics(), key); }
  static double valueOf(const std::optional<diagnostic_msgs::DiagnosticStatus>& status, const std::string& key) {
    if (status) {
      for (const auto& kv : status->values) {
        if (kv.key == key) return std::stod(kv.value);
      }
    }
    return std::numeric_limits<double>::quiet_NaN();
  }

  void publishState(const kt_msgs::LimbState& s) { state_pub_.publish(s); }
  ros::Publisher& goalPublisher() { return goal_pub_; }
  tf2_ros::Buffer& tf() { return tf_buffer_; }

 private:
  void onCommand(const kt_msgs::TendonForces::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    commands_.push_back({*msg, ros::Time::now()});
  }
  void onState(const kt_msgs::LimbState::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    states_.push_back(*msg);
  }
  void onResult(const kt_msgs::IkResult::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    results_.push_back(*msg);
  }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& status : msg->status) {
      if (status.name == kDiagnosticName) {
        diagnostics_ = status;
        diagnostics_history_.push_back(status);
        ++diagnostics_count_;
      }
    }
  }

  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Publisher goal_pub_, path_pub_, state_pub_;
  ros::Subscriber command_sub_, state_sub_, diagnostics_sub_, result_sub_;
  std::mutex mutex_;
  std::vector<Received> commands_;
  std::vector<kt_msgs::IkResult> results_;
  std::vector<kt_msgs::LimbState> states_;
  std::optional<diagnostic_msgs::DiagnosticStatus> diagnostics_;
  std::vector<diagnostic_msgs::DiagnosticStatus> diagnostics_history_;
  std::size_t diagnostics_count_ = 0;
  ros::Time last_stamp_;
};

std::unique_ptr<Harness> harness;

Eigen::Vector3d tipOf(const kt_msgs::LimbState& s) {
  return Eigen::Vector3d(s.tip_pose.position.x, s.tip_pose.position.y, s.tip_pose.position.z);
}

// Waits until the latest limb_tip transform is the latest limb state's tip: the limb has settled and its tf says so.
bool waitForTipFrame() {
  return harness->waitFor([] {
    const std::optional<kt_msgs::LimbState> state = harness->latestState();
    if (!state) return false;
    try {
      const geometry_msgs::TransformStamped t = harness->tf().lookupTransform("limb_base", "limb_tip", ros::Time(0));
      const Eigen::Vector3d tf_tip(t.transform.translation.x, t.transform.translation.y, t.transform.translation.z);
      return (tf_tip - tipOf(*state)).norm() < 1e-9;
    } catch (const tf2::TransformException&) {
      return false;
    }
  });
}

// Sends `goal` (given in limb_base) in `frame` and checks the command and the tip the limb reaches. A goal in
// limb_tip is expressed with the tip's latest transform, which is what the node must use too (at the goal's stamp,
// newer than the tip's last tf message, the lookup would fail for extrapolation).
// `goal` (limb_base) expressed in `frame` with the test's latest transform; throws tf2::TransformException.
Eigen::Vector3d inFrame(const Eigen::Vector3d& goal, const std::string& frame) {
  if (frame == "limb_base") return goal;
  geometry_msgs::PointStamped in, out;
  in.header.frame_id = "limb_base";
  in.point.x = goal.x();
  in.point.y = goal.y();
  in.point.z = goal.z();
  out = harness->tf().transform(in, frame, ros::Duration(5.0));
  return Eigen::Vector3d(out.point.x, out.point.y, out.point.z);
}

// The node's tf listener starts with the node: the goals in limb_base can all be answered before it has received
// the frame tree, and a goal in a frame it does not know yet is rejected at once (by design: the callback never
// waits for tf). So before the goals in another frame, probe until the node answers one there.
bool waitForNodeFrame(const std::string& frame) {
  return harness->waitFor([&] {
    try {
      const ros::Time stamp = harness->sendGoal(inFrame(kReachable[0], frame), frame);
      return harness->commandWithStamp(stamp, ros::Duration(1.0)).has_value();
    } catch (const tf2::TransformException&) {
      return false;
    }
  });
}

void expectReached(const Eigen::Vector3d& goal, const std::string& frame) {
  if (frame == "limb_tip") {
    ASSERT_TRUE(waitForTipFrame());
  }
  Eigen::Vector3d sent;
  ASSERT_NO_THROW(sent = inFrame(goal, frame));
  const ros::Time stamp = harness->sendGoal(sent, frame);
  const std::optional<Received> command = harness->commandWithStamp(stamp);
  ASSERT_TRUE(command) << "no command for the goal in " << frame;
  EXPECT_EQ(command->msg.header.frame_id, "limb_base");
  for (double t : command->msg.tension) {
    EXPECT_GE(t, 0.0);
    EXPECT_LE(t, 10.0);
  }
  const std::optional<kt_msgs::LimbState> state = harness->stateAfter(command->msg);
  ASSERT_TRUE(state) << "the limb did not apply the command";
  EXPECT_LT((tipOf(*state) - goal).norm(), kReachTolerance)
      << "goal (" << goal.transpose() << ") in " << frame << ", tip (" << tipOf(*state).transpose() << ")";
}

std::optional<kt_inverse::ModelKind> testedVariant() {
  std::string name;
  if (!ros::NodeHandle("~").getParam("variant", name)) return kt_inverse::kDefaultVariant;
  return kt_inverse::parseVariant(name);
}

}  // namespace

TEST(Reach, GoalsInBaseAndWorld) {
  const std::optional<kt_inverse::ModelKind> variant = testedVariant();
  ASSERT_TRUE(variant);
  const std::string model = kt_inverse::shippedModelPath(*variant);
  ASSERT_TRUE(std::ifstream(model).good()) << "no shipped model " << model;
  ASSERT_TRUE(harness->waitForNode());
  for (const Eigen::Vector3d& goal : kReachable) expectReached(goal, "limb_base");
  ASSERT_TRUE(waitForNodeFrame("world")) << "the node never answered a goal in world";
  for (const Eigen::Vector3d& goal : kReachable) expectReached(goal, "world");
  for (const Eigen::Vector3d& goal : kReachable) expectReached(goal, "limb_tip");
}

// One goal of absurd magnitude (finite: 1e38 m) once stopped the default node for good (its model
// predicted non-finite tensions from then on). It must be rejected before the model, reported on /diagnostics, and
// every good goal after it commanded and reached; also in another frame and as a goal_path pose.
TEST(Poison, AbsurdGoalThenGoodGoals) {
  ASSERT_TRUE(harness->waitForNode());
  ASSERT_TRUE(harness->waitFor([] { return harness->lastDiagnostics().has_value(); }));
  const double rejected_before = harness->diagnosticsValue("rejected_goals");
  const double failures_before = harness->diagnosticsValue("model_failures");
  const std::size_t reports_before = harness->diagnosticsHistory().size();
  const std::size_t commands_before = harness->commandCount();
  harness->sendGoal(Eigen::Vector3d(1.0e38, 0.0, 0.0), "limb_base");  // rostopic pub's {point: {x: 1.0e+38}}
  harness->sendGoal(Eigen::Vector3d(0.0, -1.0e38, 1.0e38), "world");
  harness->sendGoal(Eigen::Vector3d(1.0e300, 1.0e300, 0.0), "limb_base");  // its norm overflows
  harness->sendPath({kReachable[0], Eigen::Vector3d(1.0e38, 0.0, 0.0)}, {harness->nextStamp(), harness->nextStamp()});
  ASSERT_TRUE(harness->waitFor([&] { return harness->diagnosticsValue("rejected_goals") >= rejected_before + 4; }))
      << "the absurd goals were not all rejected";
  EXPECT_EQ(harness->commandCount(), commands_before) << "an absurd goal produced a command";
  for (int pass = 0; pass < 2; ++pass) {
    for (const Eigen::Vector3d& goal : kReachable) expectReached(goal, "limb_base");
  }
  EXPECT_EQ(harness->commandCount(), commands_before + 6) << "one command per good goal";
  EXPECT_EQ(harness->diagnosticsValue("model_failures"), failures_before) << "an absurd goal reached the model";
  // A report after the rejections says WARN with the reason.
  ASSERT_TRUE(harness->waitFor([&] { return harness->diagnosticsHistory().size() > reports_before + 1; }));
  bool warned = false;
  const std::vector<diagnostic_msgs::DiagnosticStatus> history = harness->diagnosticsHistory();
  for (std::size_t i = reports_before; i < history.size(); ++i) {
    const diagnostic_msgs::DiagnosticStatus& d = history[i];
    warned = warned ||
             (d.level == diagnostic_msgs::DiagnosticStatus::WARN && d.message.find("rejected") != std::string::npos &&
              d.message.find("max_goal_distance") != std::string::npos);
  }
  EXPECT_TRUE(warned) << "no WARN report named the rejection; last: " << history.back().message;
  EXPECT_NE(history.back().level, diagnostic_msgs::DiagnosticStatus::ERROR) << history.back().message;
}

TEST(Reject, NanAndUnknownFrameThenAGoodGoal) {
  ASSERT_TRUE(harness->waitForNode());
  ASSERT_TRUE(harness->waitFor([] { return harness->lastDiagnostics().has_value(); }));
  const double rejected_before = harness->diagnosticsValue("rejected_goals");
  const std::size_t before = harness->commandCount();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  harness->sendGoal(Eigen::Vector3d(nan, 0.1, 0.1), "limb_base");
  harness->sendGoal(Eigen::Vector3d(0.3, std::numeric_limits<double>::infinity(), 0.1), "limb_base");
  harness->sendGoal(kReachable[0], "no_such_frame");
  harness->sendGoal(kReachable[0], "");
  ros::Duration(1.0).sleep();
  EXPECT_EQ(harness->commandCount(), before) << "a rejected goal produced a command";
  EXPECT_TRUE(harness->waitFor([&] { return harness->diagnosticsValue("rejected_goals") >= rejected_before + 4; },
                               ros::Duration(3.0)));
  const ros::Time stamp = harness->sendGoal(kReachable[1], "limb_base");
  EXPECT_TRUE(harness->commandWithStamp(stamp)) << "the node no longer answers";
}

TEST(Path, ThreeWaypointsInOrder) {
  ASSERT_TRUE(harness->waitForNode());
  const std::vector<ros::Time> stamps = {harness->nextStamp(), harness->nextStamp(), harness->nextStamp()};
  harness->sendPath({kReachable[0], kReachable[1], kReachable[2]}, stamps);
  ASSERT_TRUE(harness->commandWithStamp(stamps[2])) << "the last waypoint was not commanded";
  std::vector<ros::Time> order;
  for (const Received& r : harness->commands()) {
    for (const ros::Time& s : stamps) {
      if (r.msg.header.stamp == s) order.push_back(s);
    }
  }
  EXPECT_EQ(order, stamps);

  // One bad pose rejects the whole path.
  const std::size_t before = harness->commandCount();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ros::Time rejected = harness->sendPath({kReachable[0], Eigen::Vector3d(nan, 0, 0), kReachable[2]},
                                               {harness->nextStamp(), harness->nextStamp(), harness->nextStamp()});
  const std::optional<kt_msgs::IkResult> result = harness->resultWithStamp(rejected);
  ASSERT_TRUE(result) << "no kt/ik_result for the rejected path";
  EXPECT_EQ(result->status, kt_msgs::IkResult::REJECTED);
  EXPECT_NE(result->message.find("goal_path pose 1: "), std::string::npos) << result->message;
  ros::Duration(1.0).sleep();
  EXPECT_EQ(harness->commandCount(), before);
}

// A goal_path is one request: 40 poses (more than the goal queue's 16) are all commanded, in order; 100 000 poses
// (more than max_path_poses, 10 000) are refused whole with one kt/ik_result REJECTED saying why, nothing commanded
// (it used to run its last 16 waypoints); then a goal is answered as usual.
TEST(Path, ALongPathRunsWholeAndAnOverlongOneIsRejectedWhole) {
  ASSERT_TRUE(harness->waitForNode());
  std::vector<Eigen::Vector3d> points;
  std::vector<ros::Time> stamps;
  for (int i = 0; i < 40; ++i) {
    points.push_back(kReachable[i % 3]);
    stamps.push_back(harness->nextStamp());
  }
  harness->sendPath(points, stamps);
  ASSERT_TRUE(harness->commandWithStamp(stamps.back(), ros::Duration(120.0))) << "the last waypoint was not commanded";
  std::vector<ros::Time> order;
  for (const Received& r : harness->commands()) {
    for (const ros::Time& s : stamps) {
      if (r.msg.header.stamp == s) order.push_back(s);
    }
  }
  EXPECT_EQ(order, stamps) << "every waypoint once, in order";

  ASSERT_TRUE(harness->waitFor([] {
    const auto d = harness->lastDiagnostics();
    return Harness::valueOf(d, "queued_goals") == 0 && Harness::valueOf(d, "executing") == 0;
  }));
  const std::size_t commands_before = harness->commandCount();
  const double rejected_before = harness->diagnosticsValue("rejected_goals");
  points.assign(100000, kReachable[0]);
  stamps.assign(points.size(), ros::Time(0));  // the path's stamp
  const ros::Time stamp = harness->sendPath(points, stamps);
  const std::optional<kt_msgs::IkResult> result = harness->resultWithStamp(stamp);
  ASSERT_TRUE(result) << "no kt/ik_result for the refused path";
  EXPECT_EQ(result->status, kt_msgs::IkResult::REJECTED);
  EXPECT_EQ(result->message,
            "the goal_path has 100000 poses, more than max_path_poses 10000: refused whole, none queued");
  EXPECT_EQ(result->steps, 0);
  EXPECT_TRUE(harness->waitFor([&] { return harness->diagnosticsValue("rejected_goals") >= rejected_before + 1; }));
  EXPECT_EQ(harness->commandCount(), commands_before) << "a waypoint of the refused path was commanded";
  const ros::Time good = harness->sendGoal(kReachable[1], "limb_base");
  EXPECT_TRUE(harness->commandWithStamp(good)) << "no answer after the refused path";
}

// The path's waypoints run as fast as the limb answers, so how many are still queued when ~reset arrives varies;
// what must hold is that exactly those never get a command.
TEST(Reset, ClearsTheQueue) {
  ASSERT_TRUE(harness->waitForNode());
  ros::ServiceClient client = ros::NodeHandle().serviceClient<std_srvs::Trigger>("kt_inverse_node/reset", true);
  ASSERT_TRUE(client.waitForExistence(kTimeout));
  std_srvs::Trigger trigger;
  ASSERT_TRUE(client.call(trigger));  // connects the persistent client; nothing queued yet
  std::vector<Eigen::Vector3d> points;
  std::vector<ros::Time> stamps;
  for (int i = 0; i < 16; ++i) {
    points.push_back(kReachable[i % 3]);
    stamps.push_back(harness->nextStamp());
  }
  harness->sendPath(points, stamps);
  ASSERT_TRUE(harness->commandWithStamp(stamps[0]));
  ASSERT_TRUE(client.call(trigger));
  EXPECT_TRUE(trigger.response.success);
  const std::string& message = trigger.response.message;
  const std::size_t at = message.find(" and ");
  ASSERT_NE(at, std::string::npos) << message;
  const int cleared = std::stoi(message.substr(at + 5));
  ros::Duration(2.0).sleep();
  int commanded = 0;
  for (const ros::Time& stamp : stamps) commanded += harness->commandWithStamp(stamp, ros::Duration(0)) ? 1 : 0;
  EXPECT_EQ(commanded, 16 - cleared) << message;
  ROS_INFO("reset: %d of 16 waypoints were queued and cleared", cleared);
  const ros::Time stamp = harness->sendGoal(kReachable[2], "limb_base");
  EXPECT_TRUE(harness->commandWithStamp(stamp)) << "no command after the reset";
}

// With max_goal_distance out of the way (inverse_node_model_failure.test), the absurd goal reaches the model, whose
// runtime refuses it: the node counts a model failure, reports ERROR with the reason until a step succeeds, and
// the runtime's rollback leaves the goals after it as good as before.
TEST(ModelFailure, CountedReportedAndRecovered) {
  ASSERT_TRUE(harness->waitForNode());
  ASSERT_TRUE(harness->waitFor([] { return harness->lastDiagnostics().has_value(); }));
  expectReached(kReachable[0], "limb_base");
  const double failures_before = harness->diagnosticsValue("model_failures");
  const std::size_t commands_before = harness->commandCount();
  harness->sendGoal(Eigen::Vector3d(1.0e38, 0.0, 0.0), "limb_base");
  std::optional<diagnostic_msgs::DiagnosticStatus> error;
  ASSERT_TRUE(harness->waitFor([&] {
    error = harness->lastDiagnostics();
    return error && error->level == diagnostic_msgs::DiagnosticStatus::ERROR;
  })) << "no ERROR report after the model failed";
  EXPECT_NE(error->message.find("model step failed"), std::string::npos) << error->message;
  EXPECT_EQ(Harness::valueOf(error, "model_failures"), failures_before + 1);
  EXPECT_EQ(harness->commandCount(), commands_before) << "a failed step produced a command";
  for (int pass = 0; pass < 2; ++pass) {
    for (const Eigen::Vector3d& goal : kReachable) expectReached(goal, "limb_base");
  }
  EXPECT_EQ(harness->commandCount(), commands_before + 6);
  EXPECT_TRUE(harness->waitFor([] {
    const auto d = harness->lastDiagnostics();
    return d && d->level != diagnostic_msgs::DiagnosticStatus::ERROR;
  })) << "still ERROR after good steps";
}

// The node's counters after a flood: every goal sent is received or lost (header.seq gaps), and every received goal
// was commanded, dropped from the queue, rejected or failed once the queue has drained.
struct Accounting {
  double received, lost, commanded, dropped, rejected, failed, queued, executing;
  static Accounting of(const std::optional<diagnostic_msgs::DiagnosticStatus>& d) {
    auto v = [&](const char* key) { return Harness::valueOf(d, key); };
    return {v("received_goals"), v("lost_goals"),     v("commanded_waypoints"), v("dropped_goals"),
            v("rejected_goals"), v("model_failures"), v("queued_goals"),        v("executing")};
  }
};

TEST(Flood, OneKilohertzForTenSecondsThenABurst) {
  ASSERT_TRUE(harness->waitForNode());
  // One goal first: it starts this publisher's sequence at the node, so that a loss of the flood's first goal shows.
  const ros::Time first = harness->sendGoal(kReachable[0], "limb_base");
  ASSERT_TRUE(harness->commandWithStamp(first));
  ASSERT_TRUE(harness->waitFor([] {
    const Accounting a = Accounting::of(harness->lastDiagnostics());
    return a.received >= 1 && a.queued == 0 && a.executing == 0;
  }));
  const Accounting before = Accounting::of(harness->lastDiagnostics());
  const std::size_t diagnostics_before = harness->diagnosticsCount();
  ros::WallRate rate(1000.0);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10.0);
  int sent = 0;
  while (ros::ok() && ros::WallTime::now() < end) {
    harness->sendGoal(kReachable[sent % 3], sent % 2 == 0 ? "limb_base" : "world");
    ++sent;
    rate.sleep();
  }
  EXPECT_GT(sent, 5000);
  EXPECT_GE(harness->diagnosticsCount(), diagnostics_before + 5) << "diagnostics stalled during the flood";
  // Then a burst as fast as this publisher goes, more than the publisher's and the node's queues hold: what they
  // drop must show as lost.
  for (int i = 0; i < 20000 && ros::ok(); ++i, ++sent) harness->sendGoal(kReachable[i % 3], "limb_base");
  // The queue (16) drains at the limb's pace; then a report counts every goal of the flood.
  std::optional<diagnostic_msgs::DiagnosticStatus> settled;
  ASSERT_TRUE(harness->waitFor([&] {
    settled = harness->lastDiagnostics();
    const Accounting a = Accounting::of(settled);
    return a.received - before.received + a.lost - before.lost >= sent && a.queued == 0 && a.executing == 0;
  })) << "the node's counters never covered the "
      << sent << " goals sent";
  const Accounting after = Accounting::of(settled);
  const double received = after.received - before.received, lost = after.lost - before.lost,
               commanded = after.commanded - before.commanded, dropped = after.dropped - before.dropped,
               rejected = after.rejected - before.rejected, failed = after.failed - before.failed;
  ROS_INFO(
      "flood: sent %d goals: received %g, lost before the callback %g; commanded %g, dropped %g, rejected %g, "
      "failed %g",
      sent, received, lost, commanded, dropped, rejected, failed);
  EXPECT_EQ(received + lost, sent) << "a goal sent is received or counted lost";
  EXPECT_EQ(received, commanded + dropped + rejected + failed) << "a goal received ends in exactly one counter";
  EXPECT_EQ(rejected, 0) << "the flood's goals are all valid";
  EXPECT_GT(commanded, 0);
  const ros::Time stamp = harness->sendGoal(kReachable[1], "limb_base");
  EXPECT_TRUE(harness->commandWithStamp(stamp)) << "no answer after the flood";
}

namespace {

// The process id of the ROS node `name`, asked over its XML-RPC API; nothing while it is not reachable.
std::optional<int> nodePid(const std::string& name) {
  XmlRpc::XmlRpcValue request, response, payload;
  request[0] = ros::this_node::getName();
  request[1] = name;
  if (!ros::master::execute("lookupNode", request, response, payload, false)) return std::nullopt;
  std::string host;
  uint32_t port = 0;
  if (!ros::network::splitURI(static_cast<std::string>(payload), host, port)) return std::nullopt;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue pid_request, pid_response;
  pid_request[0] = ros::this_node::getName();
  if (!client.execute("getPid", pid_request, pid_response) || client.isFault()) return std::nullopt;
  if (pid_response.getType() != XmlRpc::XmlRpcValue::TypeArray || pid_response.size() != 3) return std::nullopt;
  return static_cast<int>(pid_response[2]);
}

}  // namespace

// With bringup.launch respawn:=true, killing limb_sim_node (SIGKILL, as a crash) does not end
// the bringup: roslaunch restarts it, kt_inverse_node keeps running, and goals are commanded and reached again.
TEST(Restart, LimbSimNodeKilledAndRespawned) {
  ASSERT_TRUE(harness->waitForNode());
  expectReached(kReachable[0], "limb_base");
  const std::optional<int> limb = nodePid("/limb_sim_node"), inverse = nodePid("/kt_inverse_node");
  ASSERT_TRUE(limb && inverse);
  ASSERT_EQ(kill(static_cast<pid_t>(*limb), SIGKILL), 0);
  std::optional<int> respawned;
  ASSERT_TRUE(harness->waitFor(
      [&] {
        respawned = nodePid("/limb_sim_node");
        return respawned && *respawned != *limb;
      },
      ros::Duration(60.0)))
      << "limb_sim_node was not respawned";
  // The new limb is up when it publishes a state of its own.
  const ros::Time restarted = ros::Time::now();
  ASSERT_TRUE(harness->waitFor([&] {
    const std::optional<kt_msgs::LimbState> s = harness->latestState();
    return s && s->header.stamp > restarted;
  }));
  for (const Eigen::Vector3d& goal : kReachable) expectReached(goal, "limb_base");
  EXPECT_EQ(nodePid("/kt_inverse_node"), inverse) << "kt_inverse_node restarted too";
}

TEST(NoState, RejectedUntilTheLimbReports) {
  ASSERT_TRUE(harness->waitForNode(false));
  ASSERT_TRUE(harness->waitFor([] { return harness->lastDiagnostics().has_value(); }));
  EXPECT_EQ(harness->lastDiagnostics()->level, diagnostic_msgs::DiagnosticStatus::WARN);
  harness->sendGoal(kReachable[0], "limb_base");
  ros::Duration(1.0).sleep();
  EXPECT_EQ(harness->commandCount(), 0u);

  kt_msgs::LimbState state;
  state.header.stamp = ros::Time::now();
  state.header.frame_id = "limb_base";
  state.tip_pose.position.x = 0.6;
  state.tip_pose.orientation.w = 1.0;
  state.converged = true;
  harness->publishState(state);
  ASSERT_TRUE(harness->waitFor([] {
    const auto d = harness->lastDiagnostics();
    return d && d->level == diagnostic_msgs::DiagnosticStatus::OK;
  }));
  const ros::Time stamp = harness->sendGoal(kReachable[0], "limb_base");
  EXPECT_TRUE(harness->commandWithStamp(stamp));
}

namespace {

// kt_inverse_node run as a child process with `args` (remappings, private parameters) beside the test's master.
struct NodeRun {
  bool exited = false;  // ended by itself (exit status in `status`), not killed by the test
  int status = -1;
  std::string output;  // its stdout and stderr
};

// Runs the node until it ends. SIGINT once `interrupt(output so far)` holds; SIGKILL (exited false) if it has not
// ended 20 s after that, or after `limit` in all.
NodeRun runNode(const std::vector<std::string>& args, const std::function<bool(const std::string&)>& interrupt,
                std::chrono::seconds limit = std::chrono::seconds(60)) {
  char path[] = "/tmp/kt_inverse_node_run_XXXXXX";
  const int fd = ::mkstemp(path);
  std::vector<std::string> words = {KT_INVERSE_NODE_BINARY};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  // Its INFO lines reach the file as they are written (rosconsole buffers a redirected stdout otherwise).
  std::vector<std::string> environment = {"ROSCONSOLE_STDOUT_LINE_BUFFERED=1"};
  for (char** e = environ; *e; ++e) environment.emplace_back(*e);
  std::vector<char*> envp;
  for (std::string& e : environment) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  ::close(fd);
  const auto readOutput = [&] {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  };
  using Clock = std::chrono::steady_clock;
  Clock::time_point deadline = Clock::now() + limit;
  bool interrupted = false;
  NodeRun run;
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (!interrupted && interrupt && interrupt(readOutput())) {
      ::kill(pid, SIGINT);
      interrupted = true;
      deadline = std::min(deadline, Clock::now() + std::chrono::seconds(20));
    }
    if (Clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      run.output = readOutput();
      std::remove(path);
      return run;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  run.exited = WIFEXITED(status);
  run.status = run.exited ? WEXITSTATUS(status) : -1;
  run.output = readOutput();
  std::remove(path);
  return run;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

// ~model_file a FIFO (no writer), a device or a directory: the node stops at once with a ROS_FATAL naming it (a
// FIFO held its start-up for good, and SIGINT did not end it); a SIGINT 20 s on would only rescue a hung node.
TEST(StartUp, AModelFileThatIsNotARegularFileStopsTheNode) {
  const std::string fifo = "/tmp/kt_inverse_node_start_up_" + std::to_string(::getpid()) + ".fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string dir = "/tmp/kt_inverse_node_start_up_" + std::to_string(::getpid()) + ".d";
  ASSERT_EQ(::mkdir(dir.c_str(), 0700), 0);
  for (const auto& [file, kind] : {std::pair<std::string, std::string>{fifo, "a FIFO"},
                                   {"/dev/zero", "a character device"},
                                   {dir, "a directory"}}) {
    const auto late = [start = std::chrono::steady_clock::now()](const std::string&) {
      return std::chrono::steady_clock::now() - start > std::chrono::seconds(20);
    };
    const NodeRun run = runNode({"__name:=kt_inverse_node_bad_file", "_variant:=ffnn", "_model_file:=" + file}, late);
    EXPECT_TRUE(run.exited && run.status == 1) << file << ": " << run.output;
    EXPECT_TRUE(contains(run.output, "invalid parameters: model file (variant ffnn): " + file + ": is " + kind +
                                         ", not a regular weights file"))
        << run.output;
  }
  ::unlink(fifo.c_str());
  ::rmdir(dir.c_str());
}

// A value where a dictionary of the node's parameters belongs (~model: hello, ~feedback: 3) stops the node with the
// parameter and its type, as a wrong type of any other parameter does (it used to warn "unknown parameter" and run
// on the default limb).
TEST(StartUp, AValueWhereADictionaryBelongsStopsTheNode) {
  const auto never = [](const std::string&) { return false; };
  const std::string name = "kt_inverse_node_bad_parameter";
  const std::pair<std::string, std::string> cases[] = {
      {"_model:=hello", "parameter /" + name + "/model must be a dictionary (of keys such as /" + name +
                            "/model/axial_law), is the string 'hello'"},
      {"_feedback:=3", "parameter /" + name + "/feedback must be a dictionary (of keys such as /" + name +
                           "/feedback/adapt), is an "
                           "integer"},
      {"_model/solver:=[1, 2]", "parameter /" + name + "/model/solver must be a dictionary"},
      {"_tolerance:=[1, 2]", "parameter /" + name + "/tolerance must be a number"}};
  for (const auto& [parameter, message] : cases) {
    const NodeRun run = runNode({"__name:=" + name, "_variant:=ffnn", parameter}, never, std::chrono::seconds(30));
    EXPECT_TRUE(run.exited && run.status == 1) << parameter << ": " << run.output;
    EXPECT_TRUE(contains(run.output, message)) << parameter << ": " << run.output;
    ros::NodeHandle().deleteParam("/" + name);  // the command line's parameters stay on the master
  }
}

// ~reach_tolerance that is not a length within [0, 1 mm] (NaN, negative, huge) stops the node with the reason (a
// NaN on the command line arrives as a string: "must be a number").
TEST(StartUp, AReachToleranceThatIsNotALengthWithinBoundsStopsTheNode) {
  const auto never = [](const std::string&) { return false; };
  const std::string name = "kt_inverse_node_bad_reach_tolerance";
  for (const std::string value : {".nan", "-1.0e-6", "1.0e+3"}) {
    const std::string reason = value == ".nan" ? "reach_tolerance must be a number"
                                               : "invalid parameters: refinement: reach_tolerance must be a length "
                                                 "within [0, 0.001] m";
    const NodeRun run =
        runNode({"__name:=" + name, "_variant:=ffnn", "_reach_tolerance:=" + value}, never, std::chrono::seconds(30));
    EXPECT_TRUE(run.exited && run.status == 1) << value << ": " << run.output;
    EXPECT_TRUE(contains(run.output, reason)) << value << ": " << run.output;
    ros::NodeHandle().deleteParam("/" + name);
  }
}

// SIGINT ends the node while it waits for a master that does not answer (before any parameter is read), and once it
// runs; a good node comes up after the refused ones.
TEST(StartUp, SigintEndsTheNodeDuringItsStartUpAndWhenRunning) {
  const NodeRun waiting = runNode({"__name:=kt_inverse_node_no_master", "__master:=http://localhost:9"},
                                  [](const std::string& out) { return contains(out, "Failed to contact master"); });
  EXPECT_TRUE(waiting.exited) << "SIGINT did not end the node waiting for the master: " << waiting.output;
  const NodeRun running = runNode({"__name:=kt_inverse_node_good", "_variant:=ffnn"},
                                  [](const std::string& out) { return contains(out, "kt_inverse_node: ffnn model "); });
  EXPECT_TRUE(running.exited && running.status == 0) << running.output;
  EXPECT_TRUE(contains(running.output, "was trained for the IK model's limb")) << running.output;
}

int main(int argc, char** argv) { return kt_cosserat_sim::rostest::runWithHarness(argc, argv, "test_inverse_node", harness); }
