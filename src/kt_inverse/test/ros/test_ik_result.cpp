// rostest node for kt_inverse_node's exact IK (inverse_node_mismatch_*.test, inverse_node_ik_result.test): goals
// reached through closed-loop correction on a simulated limb whose Young's modulus differs from the IK model's,
// kt/ik_result per waypoint, an unreachable goal reported (IkResult, /diagnostics WARN, nearest-reachable marker),
// a NaN goal answered with nothing, the node's check of its model's limb against its IK model.
//   ~limb_youngs_modulus (Pa): the simulated limb's, to compute goals it reaches (its tips for known tensions)
//   ~max_commands: the commands a goal may take (1 + correction steps)
//   ~limb_tendon_friction: the simulated limb's mu (Friction.*: its goals are tips after other histories)
//   ~model_limb_difference: the parameter the node's "model limb" status names (WARN), or "" (the default) when
//                           the model was trained for its IK model's limb (OK)
#include "../friction_goals.hpp"
#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/testing/rostest_support.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PointStamped.h>
#include <gtest/gtest.h>
#include <kt_msgs/IkResult.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Core>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace {

const ros::Duration kTimeout(30.0);
constexpr const char* kDiagnosticName = "/kt_inverse_node: inverse kinematics";
constexpr const char* kModelLimbDiagnosticName = "/kt_inverse_node: model limb";

class Harness {
 public:
  Harness() {
    ros::NodeHandle nh;
    goal_pub_ = nh.advertise<geometry_msgs::PointStamped>("kt/goal", 10);
    result_sub_ = nh.subscribe("kt/ik_result", 100, &Harness::onResult, this);
    command_sub_ = nh.subscribe("kt/tendon_command", 100, &Harness::onCommand, this);
    state_sub_ = nh.subscribe("kt/limb_state", 100, &Harness::onState, this);
    diagnostics_sub_ = nh.subscribe("/diagnostics", 100, &Harness::onDiagnostics, this);
    marker_sub_ = nh.subscribe("kt/ik_markers", 10, &Harness::onMarkers, this);
  }

  bool waitFor(const std::function<bool()>& condition, ros::Duration timeout = kTimeout) {
    return kt_cosserat_sim::rostest::waitFor(condition, timeout);
  }

  // Connected, and the node has a limb state (its diagnostics no longer say it has none: a goal before it would be
  // rejected).
  bool waitForNode() {
    return waitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      if (goal_pub_.getNumSubscribers() == 0 || result_sub_.getNumPublishers() == 0 || !state_) return false;
      for (const auto& entry : diagnostics_) {
        if (entry.second.message.find("no limb state") == std::string::npos) return true;
      }
      return false;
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

  std::optional<kt_msgs::IkResult> resultFor(const ros::Time& stamp, ros::Duration timeout = kTimeout) {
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

  std::size_t commandsFor(const ros::Time& stamp) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::size_t n = 0;
    for (const kt_msgs::TendonForces& c : commands_) n += c.header.stamp == stamp;
    return n;
  }

  std::size_t resultCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return results_.size();
  }
  std::size_t commandCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_.size();
  }

  // A diagnostics report received after `after` that satisfies `condition`.
  bool diagnosticsSatisfy(const ros::Time& after,
                          const std::function<bool(const diagnostic_msgs::DiagnosticStatus&)>& condition) {
    return waitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& [at, status] : diagnostics_) {
        if (at > after && condition(status)) return true;
      }
      return false;
    });
  }

  // The node's latest "model limb" status, once one arrived.
  std::optional<diagnostic_msgs::DiagnosticStatus> modelLimbStatus() {
    waitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      return model_limb_.has_value();
    });
    std::lock_guard<std::mutex> lock(mutex_);
    return model_limb_;
  }

  bool markerShown(const std::string& ns) {
    return waitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!markers_) return false;
      for (const auto& m : markers_->markers) {
        if (m.ns == ns && m.action == visualization_msgs::Marker::ADD) return true;
      }
      return false;
    });
  }

  std::optional<Eigen::Vector3d> latestTip() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!state_) return std::nullopt;
    const auto& p = state_->tip_pose.position;
    return Eigen::Vector3d(p.x, p.y, p.z);
  }

 private:
  void onResult(const kt_msgs::IkResult::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    results_.push_back(*msg);
  }
  void onCommand(const kt_msgs::TendonForces::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    commands_.push_back(*msg);
  }
  void onState(const kt_msgs::LimbState::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = *msg;
  }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : msg->status) {
      if (s.name == kDiagnosticName) diagnostics_.emplace_back(ros::Time::now(), s);
      if (s.name == kModelLimbDiagnosticName) model_limb_ = s;
    }
  }
  void onMarkers(const visualization_msgs::MarkerArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    markers_ = *msg;
  }

  ros::Publisher goal_pub_;
  ros::Subscriber result_sub_, command_sub_, state_sub_, diagnostics_sub_, marker_sub_;
  std::mutex mutex_;
  std::vector<kt_msgs::IkResult> results_;
  std::vector<kt_msgs::TendonForces> commands_;
  std::optional<kt_msgs::LimbState> state_;
  std::vector<std::pair<ros::Time, diagnostic_msgs::DiagnosticStatus>> diagnostics_;
  std::optional<diagnostic_msgs::DiagnosticStatus> model_limb_;
  std::optional<visualization_msgs::MarkerArray> markers_;
};

std::unique_ptr<Harness> harness;

// The simulated limb's tip for T (the library's defaults, limb.yaml's, with its Young's modulus).
Eigen::Vector3d limbTip(const Eigen::Vector4d& T) {
  ros::NodeHandle pnh("~");
  kt_cosserat_sim::LimbModel model;
  pnh.getParam("limb_youngs_modulus", model.material.youngs_modulus);
  const auto solver = kt_cosserat_sim::makeForwardSolver(model, kt_cosserat_sim::SolverOptions{});
  const kt_cosserat_sim::RodSolution s = solver->solve(T);
  EXPECT_TRUE(s.converged) << s.message;
  return s.tipPosition();
}

TEST(Mismatch, GoalsOfTheLimbAreReachedWithinHalfAMillimetreInFiveCorrections) {
  ASSERT_TRUE(harness->waitForNode());
  int max_commands = 6;
  ros::NodeHandle("~").getParam("max_commands", max_commands);
  for (const Eigen::Vector4d& T :
       {Eigen::Vector4d(3, 9, 1, 4), Eigen::Vector4d(6, 2, 5, 1), Eigen::Vector4d(1, 1, 8, 3)}) {
    const Eigen::Vector3d goal = limbTip(T);
    const ros::Time stamp = harness->sendGoal(goal);
    const std::optional<kt_msgs::IkResult> result = harness->resultFor(stamp);
    ASSERT_TRUE(result.has_value()) << "no kt/ik_result for goal " << goal.transpose();
    std::printf("goal (%.4f %.4f %.4f): %d command(s), error %.4f mm, status %u %s\n", goal.x(), goal.y(), goal.z(),
                result->steps, 1e3 * result->error, result->status, result->message.c_str());
    EXPECT_EQ(result->status, kt_msgs::IkResult::REACHED) << result->message;
    EXPECT_LE(result->error, 5e-4);
    EXPECT_LE(result->steps, max_commands);
    EXPECT_EQ(harness->commandsFor(stamp), static_cast<std::size_t>(result->steps));
    const std::optional<Eigen::Vector3d> tip = harness->latestTip();
    ASSERT_TRUE(tip.has_value());
    EXPECT_LE((*tip - goal).norm(), 5e-4) << "the limb's own state";
  }
}

// A hysteretic limb: goals it reaches after other histories (friction_goals.hpp), each within 0.5 mm in at most
// max_commands commands, approach maneuvers included, all four (the node refits its IK model to the limb on the way;
// the share over many goals is kt_inverse_closed_loop_bench's, inverse_node.md); every command of a goal is
// published with its stamp and counted in steps, and the results say when a maneuver was needed.
TEST(Friction, GoalsOfOtherHistoriesAreReachedWithApproachManeuvers) {
  ASSERT_TRUE(harness->waitForNode());
  ros::NodeHandle pnh("~");
  int max_commands = 10;
  pnh.getParam("max_commands", max_commands);
  kt_cosserat_sim::LimbModel limb;
  pnh.getParam("limb_youngs_modulus", limb.material.youngs_modulus);
  pnh.getParam("limb_tendon_friction", limb.tendon_friction);
  kt_inverse::test::FrictionGoals goals(limb, 1);
  int reached = 0, with_maneuver = 0;
  for (int g = 0; g < 4; ++g) {
    const Eigen::Vector3d goal = goals.next();
    const ros::Time stamp = harness->sendGoal(goal);
    const std::optional<kt_msgs::IkResult> result = harness->resultFor(stamp, ros::Duration(120.0));
    ASSERT_TRUE(result.has_value()) << "no kt/ik_result for goal " << goal.transpose();
    std::printf("goal %d (%.4f %.4f %.4f): %d command(s), %d maneuver(s), error %.4f mm, status %u %s\n", g, goal.x(),
                goal.y(), goal.z(), result->steps, result->maneuvers, 1e3 * result->error, result->status,
                result->message.c_str());
    EXPECT_LE(result->steps, max_commands);
    EXPECT_EQ(harness->commandsFor(stamp), static_cast<std::size_t>(result->steps));
    EXPECT_EQ(result->maneuver, result->maneuvers > 0);
    reached += result->status == kt_msgs::IkResult::REACHED && result->error <= 5e-4 ? 1 : 0;
    with_maneuver += result->maneuver ? 1 : 0;
  }
  EXPECT_EQ(reached, 4);
  EXPECT_GT(with_maneuver, 0) << "these goals need approach maneuvers";
}

TEST(IkResult, UnreachableGoalIsReportedWithTheNearestDistance) {
  ASSERT_TRUE(harness->waitForNode());
  const ros::Time sent = ros::Time::now();
  const ros::Time stamp = harness->sendGoal(Eigen::Vector3d(0.3, 0.0, 0.0));  // on the axis: no bend reaches it
  const std::optional<kt_msgs::IkResult> result = harness->resultFor(stamp);
  ASSERT_TRUE(result.has_value());
  EXPECT_TRUE(result->refined);
  EXPECT_FALSE(result->reachable);
  EXPECT_EQ(result->status, kt_msgs::IkResult::UNREACHABLE) << result->message;
  // The nearest reachable tip is 197.8 mm away (kt_ik --nearest, a dense search in the refiner's tests).
  EXPECT_GT(result->nearest_distance, 0.15);
  EXPECT_LT(result->nearest_distance, 0.30);
  EXPECT_GE(result->error, result->nearest_distance - 1e-3);
  EXPECT_NE(result->message.find("unreachable"), std::string::npos);
  EXPECT_TRUE(harness->diagnosticsSatisfy(sent, [](const diagnostic_msgs::DiagnosticStatus& s) {
    return s.level == diagnostic_msgs::DiagnosticStatus::WARN && s.message.find("unreachable") != std::string::npos;
  })) << "no /diagnostics WARN naming the unreachable goal";
  EXPECT_TRUE(harness->markerShown("nearest_reachable"));
}

// The shipped model records the default limb (models/README.md); the node compares it with its IK model (~model/).
TEST(ModelLimb, TheNodeComparesItsModelsLimbWithItsIkModel) {
  std::string difference;
  ros::NodeHandle("~").getParam("model_limb_difference", difference);
  const std::optional<diagnostic_msgs::DiagnosticStatus> status = harness->modelLimbStatus();
  ASSERT_TRUE(status.has_value()) << "no \"" << kModelLimbDiagnosticName << "\" status on /diagnostics";
  // ~model_file: the file the node was expected to choose (its name), e.g. the one trained for the limb's friction.
  std::string model_file;
  if (ros::NodeHandle("~").getParam("model_file", model_file)) {
    std::string shown;
    for (const auto& kv : status->values)
      if (kv.key == "model_file") shown = kv.value;
    EXPECT_EQ(shown.substr(shown.rfind('/') + 1), model_file) << shown;
  }
  if (difference.empty()) {
    EXPECT_EQ(status->level, diagnostic_msgs::DiagnosticStatus::OK) << status->message;
    EXPECT_NE(status->message.find("was trained for the IK model's limb"), std::string::npos) << status->message;
    return;
  }
  EXPECT_EQ(status->level, diagnostic_msgs::DiagnosticStatus::WARN) << status->message;
  EXPECT_NE(status->message.find("was trained for another limb than the IK model's"), std::string::npos)
      << status->message;
  bool named = false;
  for (const auto& kv : status->values) {
    if (kv.key != difference) continue;
    named = true;
    EXPECT_NE(kv.value.find("(model) vs"), std::string::npos) << kv.value;
  }
  EXPECT_TRUE(named) << "the status does not name " << difference;
}

TEST(IkResult, NanGoalPublishesNothing) {
  ASSERT_TRUE(harness->waitForNode());
  const std::size_t results = harness->resultCount(), commands = harness->commandCount();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  harness->sendGoal(Eigen::Vector3d(nan, 0.2, 0.1));
  ros::Duration(2.0).sleep();
  EXPECT_EQ(harness->resultCount(), results);
  EXPECT_EQ(harness->commandCount(), commands);
  // The node still answers: a reachable goal afterwards is reached.
  const Eigen::Vector3d goal = limbTip(Eigen::Vector4d(3, 9, 1, 4));
  const std::optional<kt_msgs::IkResult> result = harness->resultFor(harness->sendGoal(goal));
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(result->status, kt_msgs::IkResult::REACHED) << result->message;
  EXPECT_TRUE(result->reachable);
}

}  // namespace

int main(int argc, char** argv) { return kt_cosserat_sim::rostest::runWithHarness(argc, argv, "test_ik_result", harness); }
