// rostest node for kt_inverse_node (see the *.test files beside it, which pick the tests with --gtest_filter):
// goals in, one tendon command per goal with the goal's stamp, and the simulated limb's tip close to reachable
// goals; rejections, paths, reset, a goal flood, and the node without a limb state.
#include "kt_inverse/tension_predictor.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PointStamped.h>
#include <gtest/gtest.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <Eigen/Core>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace {

const ros::Duration kTimeout(20.0);
constexpr double kReachTolerance = 0.02;  // m
constexpr const char* kDiagnosticName = "kt_inverse_node: inverse kinematics";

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
  }

  bool waitFor(const std::function<bool()>& condition, ros::Duration timeout = kTimeout) {
    const ros::Time end = ros::Time::now() + timeout;
    while (ros::ok() && ros::Time::now() < end) {
      if (condition()) return true;
      ros::Duration(0.01).sleep();
    }
    return condition();
  }

  // The node is subscribed and publishing; with `with_limb`, a limb state has arrived too.
  bool waitForNode(bool with_limb = true) {
    return waitFor([&] {
      return goal_pub_.getNumSubscribers() > 0 && command_sub_.getNumPublishers() > 0 &&
             (!with_limb || latestState().has_value());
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

  void sendPath(const std::vector<Eigen::Vector3d>& points, const std::vector<ros::Time>& stamps) {
    nav_msgs::Path path;
    path.header.frame_id = "limb_base";
    path.header.stamp = ros::Time::now();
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
  // The value of `key` in the last diagnostics, or NaN.
  double diagnosticsValue(const std::string& key) {
    const auto status = lastDiagnostics();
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
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& status : msg->status) {
      if (status.name == kDiagnosticName) {
        diagnostics_ = status;
        ++diagnostics_count_;
      }
    }
  }

  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Publisher goal_pub_, path_pub_, state_pub_;
  ros::Subscriber command_sub_, state_sub_, diagnostics_sub_;
  std::mutex mutex_;
  std::vector<Received> commands_;
  std::vector<kt_msgs::LimbState> states_;
  std::optional<diagnostic_msgs::DiagnosticStatus> diagnostics_;
  std::size_t diagnostics_count_ = 0;
  ros::Time last_stamp_;
};

std::unique_ptr<Harness> harness;

Eigen::Vector3d tipOf(const kt_msgs::LimbState& s) {
  return Eigen::Vector3d(s.tip_pose.position.x, s.tip_pose.position.y, s.tip_pose.position.z);
}

// Sends `goal` (given in limb_base) in `frame` and checks the command and the tip the limb reaches.
void expectReached(const Eigen::Vector3d& goal, const std::string& frame) {
  Eigen::Vector3d sent = goal;
  if (frame != "limb_base") {
    geometry_msgs::PointStamped in, out;
    in.header.frame_id = "limb_base";
    in.point.x = goal.x();
    in.point.y = goal.y();
    in.point.z = goal.z();
    ASSERT_NO_THROW(out = harness->tf().transform(in, frame, ros::Duration(5.0)));
    sent = Eigen::Vector3d(out.point.x, out.point.y, out.point.z);
  }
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
  for (const Eigen::Vector3d& goal : kReachable) expectReached(goal, "world");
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
  harness->sendPath({kReachable[0], Eigen::Vector3d(nan, 0, 0), kReachable[2]},
                    {harness->nextStamp(), harness->nextStamp(), harness->nextStamp()});
  ros::Duration(1.0).sleep();
  EXPECT_EQ(harness->commandCount(), before);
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

TEST(Flood, OneKilohertzForTenSeconds) {
  ASSERT_TRUE(harness->waitForNode());
  ASSERT_TRUE(harness->waitFor([] { return harness->diagnosticsCount() > 0; }));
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
  ros::Duration(3.0).sleep();  // the queue (16) drains at the limb's pace
  ROS_INFO("flood: sent %d goals, %zu commands, dropped %g, rejected %g", sent, harness->commandCount(),
           harness->diagnosticsValue("dropped_goals"), harness->diagnosticsValue("rejected_goals"));
  const ros::Time stamp = harness->sendGoal(kReachable[1], "limb_base");
  EXPECT_TRUE(harness->commandWithStamp(stamp)) << "no answer after the flood";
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

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_inverse_node");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  harness = std::make_unique<Harness>();
  const int result = RUN_ALL_TESTS();
  harness.reset();
  return result;
}
