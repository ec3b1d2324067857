// rostest node of two_limbs.test: launch/two_limbs.launch (limbs `left` and `right`, each bringup.launch in its own
// namespace, mounts 0.8 m apart, clicked_goals on) drives both limbs independently. Their tf frames are distinct,
// both exist and sit where their mounts say; a goal to one limb (its own kt/goal, in world or in its base frame) is
// REACHED on that limb's kt/ik_result with that limb's tip at the goal, and the other limb receives no command and
// no result for it; the diagnostics of the two inverse nodes are named apart; a point on left/clicked_point (rviz's
// Publish Point tool) becomes a goal of the left limb.
//   ~limb: the limb file of both limbs, to compute goals they reach
#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/limb_file.hpp"
#include "kt_cosserat_sim/testing/rostest_support.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PointStamped.h>
#include <gtest/gtest.h>
#include <kt_msgs/IkResult.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace {

const ros::Duration kTimeout(60.0);
constexpr double kReachTolerance = 0.0005;  // m: well inside the node's tolerance (2 mm); refinement is exact

bool waitFor(const std::function<bool()>& condition, ros::Duration timeout = kTimeout) {
  return kt_cosserat_sim::rostest::waitFor(condition, timeout);
}

Eigen::Vector3d toEigen(const geometry_msgs::Point& p) { return Eigen::Vector3d(p.x, p.y, p.z); }

// One limb's side of the graph, seen from the root namespace: /<name>/kt/...
class Limb {
 public:
  Limb(ros::NodeHandle& nh, const std::string& name) : name(name) {
    goal_pub_ = nh.advertise<geometry_msgs::PointStamped>(name + "/kt/goal", 10);
    clicked_pub_ = nh.advertise<geometry_msgs::PointStamped>(name + "/clicked_point", 10);
    subs_.push_back(nh.subscribe(name + "/kt/ik_result", 100, &Limb::onResult, this));
    subs_.push_back(nh.subscribe(name + "/kt/limb_state", 100, &Limb::onState, this));
    subs_.push_back(nh.subscribe(name + "/kt/tendon_command", 100, &Limb::onCommand, this));
  }

  const std::string name;
  std::string frame(const std::string& link) const { return name + "/" + link; }

  bool connected() const { return goal_pub_.getNumSubscribers() > 0 && clicked_pub_.getNumSubscribers() > 0; }

  ros::Time send(const Eigen::Vector3d& p, const std::string& frame_id, bool clicked = false) {
    geometry_msgs::PointStamped goal;
    goal.header.stamp = ros::Time::now();
    goal.header.frame_id = frame_id;
    goal.point.x = p.x();
    goal.point.y = p.y();
    goal.point.z = p.z();
    (clicked ? clicked_pub_ : goal_pub_).publish(goal);
    return goal.header.stamp;
  }

  std::optional<kt_msgs::IkResult> resultFor(const ros::Time& stamp, ros::Duration timeout = kTimeout) {
    std::optional<kt_msgs::IkResult> found;
    waitFor(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          for (const kt_msgs::IkResult& r : results_)
            if (r.header.stamp == stamp) found = r;
          return found.has_value();
        },
        timeout);
    return found;
  }

  bool hasResultFor(const ros::Time& stamp) {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::any_of(results_.begin(), results_.end(),
                       [&](const kt_msgs::IkResult& r) { return r.header.stamp == stamp; });
  }

  std::size_t commands() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_.size();
  }

  bool commandedFor(const ros::Time& stamp) {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::any_of(commands_.begin(), commands_.end(),
                       [&](const kt_msgs::TendonForces& c) { return c.header.stamp == stamp; });
  }

  // The tip (base frame) of the first limb state received after `after` that applies `tension`.
  std::optional<Eigen::Vector3d> tipUnder(const boost::array<double, 4>& tension, const ros::Time& after) {
    std::optional<Eigen::Vector3d> tip;
    waitFor([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& [at, s] : states_) {
        if (at > after && std::equal(tension.begin(), tension.end(), s.tension.begin())) {
          tip = toEigen(s.tip_pose.position);
          break;
        }
      }
      return tip.has_value();
    });
    return tip;
  }

  std::optional<kt_msgs::LimbState> lastState() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (states_.empty()) return std::nullopt;
    return states_.back().second;
  }

  ros::Time lastStateTime() {
    std::lock_guard<std::mutex> lock(mutex_);
    return states_.empty() ? ros::Time() : states_.back().first;
  }

 private:
  void onResult(const kt_msgs::IkResult::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    results_.push_back(*msg);
  }
  void onState(const kt_msgs::LimbState::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    states_.emplace_back(ros::Time::now(), *msg);
    if (states_.size() > 2000) states_.erase(states_.begin(), states_.begin() + 1000);  // 20 Hz: bounded
  }
  void onCommand(const kt_msgs::TendonForces::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    commands_.push_back(*msg);
  }

  ros::Publisher goal_pub_, clicked_pub_;
  std::vector<ros::Subscriber> subs_;
  std::mutex mutex_;
  std::vector<kt_msgs::IkResult> results_;
  std::vector<std::pair<ros::Time, kt_msgs::LimbState>> states_;
  std::vector<kt_msgs::TendonForces> commands_;
};

class Harness {
 public:
  Harness() : tf_listener_(tf_buffer_), left(nh_, "left"), right(nh_, "right") {
    diagnostics_sub_ = nh_.subscribe("/diagnostics", 100, &Harness::onDiagnostics, this);
  }

  // Both limbs run: each inverse node has a limb state (its diagnostics no longer say it has none), listens for
  // goals and clicked points, and tf knows both tips.
  bool waitForBoth() {
    return waitFor([&] {
      return hasState("/left/kt_inverse_node") && hasState("/right/kt_inverse_node") && left.connected() &&
             right.connected() && left.lastState() && right.lastState() &&
             tf_buffer_.canTransform("world", left.frame("limb_tip"), ros::Time(0)) &&
             tf_buffer_.canTransform("world", right.frame("limb_tip"), ros::Time(0));
    });
  }

  std::optional<Eigen::Isometry3d> pose(const std::string& target, const std::string& source) {
    try {
      const geometry_msgs::TransformStamped t = tf_buffer_.lookupTransform(target, source, ros::Time(0));
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() =
          Eigen::Vector3d(t.transform.translation.x, t.transform.translation.y, t.transform.translation.z);
      T.linear() = Eigen::Quaterniond(t.transform.rotation.w, t.transform.rotation.x, t.transform.rotation.y,
                                      t.transform.rotation.z)
                       .toRotationMatrix();
      return T;
    } catch (const tf2::TransformException&) {
      return std::nullopt;
    }
  }

  bool frameExists(const std::string& frame) { return tf_buffer_._frameExists(frame); }

  std::set<std::string> diagnosticNames() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::set<std::string> names;
    for (const auto& [name, status] : diagnostics_) names.insert(name);
    return names;
  }

  std::optional<diagnostic_msgs::DiagnosticStatus> diagnostic(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = diagnostics_.find(name);
    if (it == diagnostics_.end()) return std::nullopt;
    return it->second;
  }

 private:
  bool hasState(const std::string& node) {
    const std::optional<diagnostic_msgs::DiagnosticStatus> s = diagnostic(node + ": inverse kinematics");
    return s && s->message.find("no limb state") == std::string::npos;
  }

  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : msg->status) diagnostics_[s.name] = s;
  }

  ros::NodeHandle nh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Subscriber diagnostics_sub_;
  std::mutex mutex_;
  std::map<std::string, diagnostic_msgs::DiagnosticStatus> diagnostics_;

 public:
  Limb left, right;
};

std::unique_ptr<Harness> harness;

// A tip the limb reaches (both limbs share the limb file), in its base frame.
Eigen::Vector3d reachableTip(const Eigen::Vector4d& tensions) {
  ros::NodeHandle pnh("~");
  std::string limb_file;
  EXPECT_TRUE(pnh.getParam("limb", limb_file));
  const kt_cosserat_sim::LimbFile limb = kt_cosserat_sim::readLimbFile(limb_file);
  const kt_cosserat_sim::RodSolution s =
      kt_cosserat_sim::makeForwardSolver(limb.model, limb.solver, limb.solver_kind)->solve(tensions);
  EXPECT_TRUE(s.converged) << s.message;
  return s.tipPosition();
}

TEST(TwoLimbs, TfFramesAreDistinctAndBothExistWhereTheirMountsAre) {
  ASSERT_TRUE(harness->waitForBoth()) << "the two limbs did not come up (limb states, goal subscribers, tf)";
  const std::optional<Eigen::Isometry3d> left = harness->pose("world", "left/limb_base");
  const std::optional<Eigen::Isometry3d> right = harness->pose("world", "right/limb_base");
  ASSERT_TRUE(left && right) << "world -> left/limb_base or world -> right/limb_base missing";
  // The shipped URDF's mount (base 1 m above the origin, hanging) moved by left_xyz / right_xyz of two_limbs.test.
  EXPECT_LT((left->translation() - Eigen::Vector3d(0, 0.4, 1.0)).norm(), 1e-9) << left->translation().transpose();
  EXPECT_LT((right->translation() - Eigen::Vector3d(0, -0.4, 1.0)).norm(), 1e-9) << right->translation().transpose();
  EXPECT_TRUE(left->linear().isApprox(right->linear(), 1e-12));
  for (const char* frame : {"left/limb_tip", "right/limb_tip"}) EXPECT_TRUE(harness->frameExists(frame)) << frame;
  // Nothing of a limb is on the unprefixed frames: a third "limb" would collide with either.
  for (const char* frame : {"limb_base", "limb_tip", "left/world", "right/world"})
    EXPECT_FALSE(harness->frameExists(frame)) << frame;
}

// Different goals at once, one in world and one in the limb's base frame: each is reached on its own limb only.
TEST(TwoLimbs, EachLimbReachesItsOwnGoal) {
  ASSERT_TRUE(harness->waitForBoth());
  Limb& left = harness->left;
  Limb& right = harness->right;
  const Eigen::Vector3d left_goal = reachableTip({3, 9, 1, 4});
  const Eigen::Vector3d right_goal = reachableTip({6, 2, 5, 1});
  const std::optional<Eigen::Isometry3d> world_T_left = harness->pose("world", "left/limb_base");
  ASSERT_TRUE(world_T_left);
  const Eigen::Vector3d left_goal_world = *world_T_left * left_goal;

  const ros::Time sent = ros::Time::now();
  const ros::Time left_stamp = left.send(left_goal_world, "world");
  const ros::Time right_stamp = right.send(right_goal, "right/limb_base");
  const std::optional<kt_msgs::IkResult> left_result = left.resultFor(left_stamp);
  const std::optional<kt_msgs::IkResult> right_result = right.resultFor(right_stamp);
  ASSERT_TRUE(left_result) << "no left/kt/ik_result for the left goal";
  ASSERT_TRUE(right_result) << "no right/kt/ik_result for the right goal";
  EXPECT_EQ(left_result->status, kt_msgs::IkResult::REACHED) << left_result->message;
  EXPECT_EQ(right_result->status, kt_msgs::IkResult::REACHED) << right_result->message;
  EXPECT_EQ(left_result->header.frame_id, "left/limb_base");
  EXPECT_EQ(right_result->header.frame_id, "right/limb_base");
  EXPECT_LT((toEigen(left_result->goal) - left_goal).norm(), 1e-9)
      << "the world goal was not moved into left/limb_base";
  EXPECT_FALSE(left.hasResultFor(right_stamp));
  EXPECT_FALSE(right.hasResultFor(left_stamp));
  EXPECT_FALSE(left.commandedFor(right_stamp));
  EXPECT_FALSE(right.commandedFor(left_stamp));

  // Each limb's own state under its last command has its tip at its goal, and so has its tip frame in world.
  const std::optional<Eigen::Vector3d> left_tip = left.tipUnder(left_result->tension, sent);
  const std::optional<Eigen::Vector3d> right_tip = right.tipUnder(right_result->tension, sent);
  ASSERT_TRUE(left_tip && right_tip) << "a limb never reported its last command's tensions";
  EXPECT_LT((*left_tip - left_goal).norm(), kReachTolerance);
  EXPECT_LT((*right_tip - right_goal).norm(), kReachTolerance);
  const std::optional<Eigen::Isometry3d> world_T_right = harness->pose("world", "right/limb_base");
  ASSERT_TRUE(world_T_right);
  EXPECT_TRUE(waitFor([&] {
    const std::optional<Eigen::Isometry3d> l = harness->pose("world", "left/limb_tip");
    const std::optional<Eigen::Isometry3d> r = harness->pose("world", "right/limb_tip");
    return l && r && (l->translation() - left_goal_world).norm() < kReachTolerance &&
           (r->translation() - *world_T_right * right_goal).norm() < kReachTolerance;
  })) << "the tips' tf frames are not at the goals";
}

// A goal to the left limb moves only the left limb: the right one gets no command, no result and keeps its shape.
TEST(TwoLimbs, AGoalToOneLimbLeavesTheOtherAlone) {
  ASSERT_TRUE(harness->waitForBoth());
  Limb& left = harness->left;
  Limb& right = harness->right;
  const std::optional<kt_msgs::LimbState> right_before = right.lastState();
  ASSERT_TRUE(right_before);
  const std::size_t right_commands = right.commands();
  const ros::Time stamp = left.send(reachableTip({0, 4, 2, 0}), "left/limb_base");
  const std::optional<kt_msgs::IkResult> result = left.resultFor(stamp);
  ASSERT_TRUE(result) << "no left/kt/ik_result";
  EXPECT_EQ(result->status, kt_msgs::IkResult::REACHED) << result->message;
  // The right limb republishes its state at 20 Hz: one received after the left goal's result must be unchanged.
  const ros::Time after = ros::Time::now();
  ASSERT_TRUE(waitFor([&] { return right.lastStateTime() > after; }));
  const std::optional<kt_msgs::LimbState> right_after = right.lastState();
  EXPECT_TRUE(std::equal(right_before->tension.begin(), right_before->tension.end(), right_after->tension.begin()));
  EXPECT_LT((toEigen(right_after->tip_pose.position) - toEigen(right_before->tip_pose.position)).norm(), 1e-12);
  EXPECT_EQ(right.commands(), right_commands) << "the right limb was commanded by the left limb's goal";
  EXPECT_FALSE(right.hasResultFor(stamp));
}

TEST(TwoLimbs, DiagnosticsAreNamedByNamespace) {
  ASSERT_TRUE(harness->waitForBoth());
  ASSERT_TRUE(waitFor([&] {
    return harness->diagnostic("/left/kt_inverse_node: model limb") &&
           harness->diagnostic("/right/kt_inverse_node: model limb");
  }));
  const std::optional<diagnostic_msgs::DiagnosticStatus> left =
      harness->diagnostic("/left/kt_inverse_node: inverse kinematics");
  const std::optional<diagnostic_msgs::DiagnosticStatus> right =
      harness->diagnostic("/right/kt_inverse_node: inverse kinematics");
  ASSERT_TRUE(left && right);
  EXPECT_EQ(left->hardware_id, "left/limb_base");
  EXPECT_EQ(right->hardware_id, "right/limb_base");
  for (const std::string& name : harness->diagnosticNames()) {
    EXPECT_TRUE(name.rfind("/left/", 0) == 0 || name.rfind("/right/", 0) == 0)
        << "a status not named by its limb: " << name;
  }
}

// rviz's Publish Point tool: a point in the fixed frame on left/clicked_point is a goal of the left limb only.
TEST(TwoLimbs, AClickedPointIsAGoalOfItsNamespacesLimb) {
  ASSERT_TRUE(harness->waitForBoth());
  Limb& left = harness->left;
  const std::optional<Eigen::Isometry3d> world_T_left = harness->pose("world", "left/limb_base");
  ASSERT_TRUE(world_T_left);
  const Eigen::Vector3d goal = reachableTip({0, 5, 0, 0});
  const ros::Time stamp = left.send(*world_T_left * goal, "world", /*clicked=*/true);
  const std::optional<kt_msgs::IkResult> result = left.resultFor(stamp);
  ASSERT_TRUE(result) << "no left/kt/ik_result for the point on left/clicked_point";
  EXPECT_EQ(result->status, kt_msgs::IkResult::REACHED) << result->message;
  EXPECT_LT((toEigen(result->goal) - goal).norm(), 1e-9);
  EXPECT_FALSE(harness->right.hasResultFor(stamp));
  EXPECT_FALSE(harness->right.commandedFor(stamp));
}

// Clicks the limb cannot follow go through the same goal policy: a point on the floor grid under the limb (1 m
// below its base) is driven to the nearest reachable tip and reported UNREACHABLE, a NaN point is refused (never
// REACHED), and the next good click is still reached.
TEST(TwoLimbs, ClickedPointsTheLimbCannotFollowAreAnsweredAndTheNextOneIsReached) {
  ASSERT_TRUE(harness->waitForBoth());
  Limb& left = harness->left;
  const std::optional<Eigen::Isometry3d> world_T_left = harness->pose("world", "left/limb_base");
  ASSERT_TRUE(world_T_left);
  const Eigen::Vector3d floor(world_T_left->translation().x(), world_T_left->translation().y(), 0.0);
  const std::optional<kt_msgs::IkResult> on_floor = left.resultFor(left.send(floor, "world", /*clicked=*/true));
  ASSERT_TRUE(on_floor) << "no left/kt/ik_result for a clicked point on the floor";
  EXPECT_EQ(on_floor->status, kt_msgs::IkResult::UNREACHABLE) << on_floor->message;
  EXPECT_FALSE(on_floor->reachable);
  EXPECT_GT(on_floor->nearest_distance, 0.1);

  const ros::Time nan_stamp = left.send(Eigen::Vector3d(std::nan(""), 0.0, 0.0), "world", /*clicked=*/true);
  const std::optional<kt_msgs::IkResult> nan_result = left.resultFor(nan_stamp, ros::Duration(2.0));
  // A refused goal is answered by a REJECTED result or by none (the goal policy's log and diagnostics): never more.
  if (nan_result) {
    EXPECT_EQ(nan_result->status, kt_msgs::IkResult::REJECTED) << nan_result->message;
  }
  EXPECT_FALSE(left.commandedFor(nan_stamp));

  const Eigen::Vector3d goal = reachableTip({2, 0, 0, 3});
  const std::optional<kt_msgs::IkResult> result = left.resultFor(left.send(*world_T_left * goal, "world", true));
  ASSERT_TRUE(result) << "no left/kt/ik_result for the good click after the bad ones";
  EXPECT_EQ(result->status, kt_msgs::IkResult::REACHED) << result->message;
}

}  // namespace

int main(int argc, char** argv) { return kt_cosserat_sim::rostest::runWithHarness(argc, argv, "test_two_limbs", harness); }
