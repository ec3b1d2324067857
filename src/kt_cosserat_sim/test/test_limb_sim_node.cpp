// rostest node for limb_sim_node (see limb_sim_node.test and limb_sim_failed_solve.test): tendon commands in,
// and what comes out must be what the library computes for the same parameters.
//
// The expected results come from a second solver built here from the parameters on the server (read key by key,
// independently of the node's loader), replaying the node's sequence of solves: the rest shape at start-up, then
// every accepted command in order. The node warm-starts from its previous solution, so the replay makes the
// comparison exact (1e-9) rather than "within the solver tolerance". The tests of one binary therefore run in
// declaration order and share that replay.
#include "kt_cosserat_sim/limb_description.hpp"
#include "limb_state_conversions.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <vector>

using namespace kt_cosserat_sim;
using namespace kt_cosserat_sim::limb_sim;

namespace {

constexpr double kTolerance = 1e-9;
const ros::Duration kTimeout(20.0);

// The parameters the .test files set, read straight from the server; everything else is the library default.
struct Expected {
  LimbModel model;
  SolverOptions options;
  std::unique_ptr<ForwardSolver> solver;

  void load() {
    ros::NodeHandle sim("limb_sim_node");
    auto number = [&](const char* key, double& value) { sim.getParam(key, value); };
    number("geometry/length", model.geometry.length);
    number("environment/fluid_density", model.environment.fluid_density);
    number("environment/gravity", model.environment.gravity);
    number("max_tension", model.max_tension);
    sim.getParam("solver/nodes", options.nodes);
    std::string law;
    if (sim.getParam("axial_law", law) && law == "extensible") model.axial_law = AxialLaw::kExtensible;
    solver = makeForwardSolver(model, options);
  }
};

class Listener {
 public:
  Listener() {
    ros::NodeHandle nh;
    state_sub_ = nh.subscribe("kt/limb_state", 100, &Listener::onState, this);
    tip_sub_ = nh.subscribe("kt/tip_pose", 100, &Listener::onTip, this);
    marker_sub_ = nh.subscribe("kt/markers", 10, &Listener::onMarkers, this);
    command_pub_ = nh.advertise<kt_msgs::TendonForces>("kt/tendon_command", 10);
  }

  bool waitForSimulator() {
    const ros::Time end = ros::Time::now() + kTimeout;
    while (ros::ok() && ros::Time::now() < end) {
      if (command_pub_.getNumSubscribers() > 0 && stateCount() > 0) return true;
      ros::Duration(0.02).sleep();
    }
    return false;
  }

  void command(double t1, double t2, double t3, double t4) {
    kt_msgs::TendonForces msg;
    msg.header.stamp = ros::Time::now();
    msg.tension = {t1, t2, t3, t4};
    command_pub_.publish(msg);
  }

  std::size_t stateCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return states_.size();
  }

  // The first state from index `from` on whose tensions equal `T`; false on timeout.
  bool waitForState(const Tensions& T, std::size_t from, kt_msgs::LimbState& out, std::size_t* index = nullptr) {
    const ros::Time end = ros::Time::now() + kTimeout;
    while (ros::ok() && ros::Time::now() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (std::size_t k = from; k < states_.size(); ++k) {
          if (toTensionsOf(states_[k]) == T) {
            out = states_[k];
            if (index) *index = k;
            return true;
          }
        }
      }
      ros::Duration(0.005).sleep();
    }
    return false;
  }

  std::vector<kt_msgs::LimbState> statesBetween(std::size_t from, std::size_t to) {
    std::lock_guard<std::mutex> lock(mutex_);
    return {states_.begin() + from, states_.begin() + std::min(to, states_.size())};
  }

  // Waits until `accept` holds for the latest message of that topic.
  bool waitForTip(const std::function<bool(const geometry_msgs::PoseStamped&)>& accept) {
    return waitFor([&] { return have_tip_ && accept(tip_); });
  }
  bool waitForMarkers(const std::function<bool(const visualization_msgs::MarkerArray&)>& accept) {
    return waitFor([&] { return have_markers_ && accept(markers_); });
  }

  static Tensions toTensionsOf(const kt_msgs::LimbState& s) {
    return Tensions(s.tension[0], s.tension[1], s.tension[2], s.tension[3]);
  }

 private:
  bool waitFor(const std::function<bool()>& condition) {
    const ros::Time end = ros::Time::now() + kTimeout;
    while (ros::ok() && ros::Time::now() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (condition()) return true;
      }
      ros::Duration(0.005).sleep();
    }
    return false;
  }
  void onState(const kt_msgs::LimbState& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    states_.push_back(msg);
  }
  void onTip(const geometry_msgs::PoseStamped& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    tip_ = msg;
    have_tip_ = true;
  }
  void onMarkers(const visualization_msgs::MarkerArray& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    markers_ = msg;
    have_markers_ = true;
  }

  std::mutex mutex_;
  std::vector<kt_msgs::LimbState> states_;
  geometry_msgs::PoseStamped tip_;
  visualization_msgs::MarkerArray markers_;
  bool have_tip_ = false, have_markers_ = false;
  ros::Subscriber state_sub_, tip_sub_, marker_sub_;
  ros::Publisher command_pub_;
};

Expected* expected = nullptr;
Listener* listener = nullptr;
bool simulator_up = false;

Eigen::Vector3d vec(const geometry_msgs::Point& p) { return {p.x, p.y, p.z}; }

// The state must carry `solution`'s shape and report.
void expectStateIs(const kt_msgs::LimbState& state, const RodSolution& solution) {
  ASSERT_TRUE(solution.converged) << solution.message;
  EXPECT_EQ(state.header.frame_id, "limb_base");
  EXPECT_TRUE(state.converged) << state.message;
  EXPECT_TRUE(state.message.empty()) << state.message;
  EXPECT_EQ(state.iterations, solution.iterations);
  EXPECT_NEAR(state.residual, solution.residual, kTolerance);
  for (int i = 0; i < kTendonCount; ++i) EXPECT_EQ(state.tension[i], solution.tensions(i));
  ASSERT_EQ(state.backbone.size(), solution.p.size());
  for (std::size_t k = 0; k < solution.p.size(); ++k) {
    EXPECT_LT((vec(state.backbone[k]) - solution.p[k]).norm(), kTolerance) << "node " << k;
  }
  EXPECT_LT((vec(state.tip_pose.position) - solution.tipPosition()).norm(), kTolerance);
  const Eigen::Matrix3d R = toIsometry(state.tip_pose).linear();
  EXPECT_LT((R - messageFrame(solution.tipOrientation())).norm(), kTolerance);
}

void commandAndCompare(double t1, double t2, double t3, double t4) {
  const std::size_t from = listener->stateCount();
  listener->command(t1, t2, t3, t4);
  const Tensions T(t1, t2, t3, t4);
  kt_msgs::LimbState state;
  ASSERT_TRUE(listener->waitForState(T, from, state)) << "no state for the command " << T.transpose();
  expectStateIs(state, expected->solver->solve(T));
}

}  // namespace

// ---- limb_sim_node.test ----

TEST(LimbSimNode, RestStateIsTheLibrarysRestShape) {
  ASSERT_TRUE(simulator_up) << "limb_sim_node did not come up (no subscriber on kt/tendon_command, no kt/limb_state)";
  kt_msgs::LimbState state;
  ASSERT_TRUE(listener->waitForState(Tensions::Zero(), 0, state));
  const RodSolution rest = expected->solver->solve(Tensions::Zero());
  expectStateIs(state, rest);
  EXPECT_EQ(static_cast<int>(state.backbone.size()), expected->options.nodes);
  EXPECT_NEAR(state.tip_pose.position.x, expected->model.geometry.length, 1e-9);
}

TEST(LimbSimNode, CommandGivesTheLibrarysState) {
  commandAndCompare(2.0, 0.0, 0.0, 0.0);
  commandAndCompare(0.0, 3.5, 0.0, 1.0);
  commandAndCompare(1.0, 1.0, 1.0, 1.0);
  commandAndCompare(0.0, 0.0, 7.25, 0.0);
}

TEST(LimbSimNode, TipPoseAndTfMatchTheState) {
  const std::size_t from = listener->stateCount();
  listener->command(0.0, 0.0, 0.0, 4.0);
  const Tensions T(0.0, 0.0, 0.0, 4.0);
  kt_msgs::LimbState state;
  ASSERT_TRUE(listener->waitForState(T, from, state));
  expectStateIs(state, expected->solver->solve(T));
  EXPECT_LT(state.tip_pose.position.z, -0.01);  // tendon 4 lies on -z: the tip bends toward -z

  EXPECT_TRUE(listener->waitForTip([&](const geometry_msgs::PoseStamped& tip) {
    return tip.header.frame_id == "limb_base" && tip.pose == state.tip_pose;
  })) << "no /kt/tip_pose equal to the state's tip pose";

  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener tf_listener(buffer);
  geometry_msgs::TransformStamped tip;
  const ros::Time end = ros::Time::now() + kTimeout;
  bool matched = false;
  while (ros::ok() && ros::Time::now() < end && !matched) {
    try {
      tip = buffer.lookupTransform("limb_base", "limb_tip", ros::Time(0));
      const auto& t = tip.transform.translation;
      matched = (Eigen::Vector3d(t.x, t.y, t.z) - vec(state.tip_pose.position)).norm() < kTolerance;
    } catch (const tf2::TransformException&) {
    }
    if (!matched) ros::Duration(0.02).sleep();
  }
  ASSERT_TRUE(matched) << "tf limb_base -> limb_tip never matched the state's tip";
  const auto& q = tip.transform.rotation;
  const Eigen::Matrix3d R_tf = Eigen::Quaterniond(q.w, q.x, q.y, q.z).toRotationMatrix();
  EXPECT_LT((R_tf - toIsometry(state.tip_pose).linear()).norm(), kTolerance);

  // The static mount from the test URDF (test/limb_test.urdf): xyz 0.1 -0.2 1.5, rpy 0 pi/2 0 (hanging).
  geometry_msgs::TransformStamped mount;
  ASSERT_NO_THROW(mount = buffer.lookupTransform("world", "limb_base", ros::Time(0), ros::Duration(10.0)));
  EXPECT_NEAR(mount.transform.translation.x, 0.1, 1e-12);
  EXPECT_NEAR(mount.transform.translation.y, -0.2, 1e-12);
  EXPECT_NEAR(mount.transform.translation.z, 1.5, 1e-12);
  const auto& m = mount.transform.rotation;
  const Eigen::Vector3d down = Eigen::Quaterniond(m.w, m.x, m.y, m.z) * Eigen::Vector3d::UnitX();
  EXPECT_LT((down - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12) << "+x of limb_base must point down";
  // And the chain world -> limb_tip composes.
  EXPECT_NO_THROW(buffer.lookupTransform("world", "limb_tip", ros::Time(0)));
}

TEST(LimbSimNode, MarkersShowTheState) {
  kt_msgs::LimbState state;
  ASSERT_TRUE(listener->waitForState(Tensions(0.0, 0.0, 0.0, 4.0), 0, state));
  EXPECT_TRUE(listener->waitForMarkers([&](const visualization_msgs::MarkerArray& a) {
    return a.markers.size() == 6 && (vec(a.markers.back().pose.position) - vec(state.tip_pose.position)).norm() < 1e-12;
  })) << "no /kt/markers with the tip of the last state";
  listener->waitForMarkers([&](const visualization_msgs::MarkerArray& a) {
    EXPECT_EQ(a.markers[0].type, visualization_msgs::Marker::TRIANGLE_LIST);
    EXPECT_EQ(a.markers[0].header.frame_id, "limb_base");
    EXPECT_EQ(a.markers[0].points.size(), a.markers[0].colors.size());
    EXPECT_GT(a.markers[0].points.size(), 0u);
    for (int i = 1; i <= kTendonCount; ++i) {
      EXPECT_EQ(a.markers[i].type, visualization_msgs::Marker::LINE_STRIP);
      EXPECT_EQ(a.markers[i].points.size(), state.backbone.size());
    }
    EXPECT_EQ(a.markers[5].type, visualization_msgs::Marker::SPHERE);
    EXPECT_GT(a.markers[5].color.g, a.markers[5].color.r);  // converged
    return true;
  });
}

TEST(LimbSimNode, InvalidTensionsAreRejectedAndTheStateIsUnchanged) {
  kt_msgs::LimbState before;
  ASSERT_TRUE(listener->waitForState(Tensions(0.0, 0.0, 0.0, 4.0), 0, before));
  const std::size_t from = listener->stateCount();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  listener->command(nan, 1.0, 0.0, 0.0);
  listener->command(1.0, -0.5, 0.0, 0.0);
  listener->command(std::numeric_limits<double>::infinity(), 0.0, 0.0, 0.0);
  // Commands are handled in order: every state before the one for this command comes from the old state. The
  // replay solver does not see the rejected commands, so the comparison also shows the warm start was untouched.
  const Tensions next(0.0, 2.5, 0.0, 0.0);
  listener->command(next(0), next(1), next(2), next(3));
  kt_msgs::LimbState after;
  std::size_t index = 0;
  ASSERT_TRUE(listener->waitForState(next, from, after, &index));
  for (const kt_msgs::LimbState& s : listener->statesBetween(from, index)) {
    EXPECT_EQ(Listener::toTensionsOf(s), Listener::toTensionsOf(before));
    EXPECT_EQ(s.tip_pose, before.tip_pose);
    EXPECT_EQ(s.backbone, before.backbone);
  }
  expectStateIs(after, expected->solver->solve(next));
}

TEST(LimbSimNode, TensionsAboveTheMaximumAreClamped) {
  const double max = expected->model.max_tension;
  const std::size_t from = listener->stateCount();
  listener->command(max + 2.0, 0.0, 3.0, 0.0);
  const Tensions clamped(max, 0.0, 3.0, 0.0);
  kt_msgs::LimbState state;
  ASSERT_TRUE(listener->waitForState(clamped, from, state)) << "no state with the clamped tensions";
  expectStateIs(state, expected->solver->solve(clamped));
}

// ---- limb_sim_failed_solve.test: the extensible law under co-contraction ----

TEST(FailedSolve, KeepsTheLastGoodShapeAndSaysSo) {
  ASSERT_TRUE(simulator_up) << "limb_sim_node did not come up (no subscriber on kt/tendon_command, no kt/limb_state)";
  ASSERT_EQ(expected->model.axial_law, AxialLaw::kExtensible) << "run with limb_sim_failed_solve.test";
  kt_msgs::LimbState rest;
  ASSERT_TRUE(listener->waitForState(Tensions::Zero(), 0, rest));
  expectStateIs(rest, expected->solver->solve(Tensions::Zero()));
  commandAndCompare(3.0, 0.0, 0.0, 0.0);
  kt_msgs::LimbState good;
  ASSERT_TRUE(listener->waitForState(Tensions(3.0, 0.0, 0.0, 0.0), 0, good));

  const double max = expected->model.max_tension;
  const Tensions all(max, max, max, max);
  const RodSolution failure = expected->solver->solve(all);
  ASSERT_FALSE(failure.converged) << "the library solved full co-contraction with the extensible law";
  const std::size_t from = listener->stateCount();
  listener->command(max, max, max, max);
  kt_msgs::LimbState failed;
  ASSERT_TRUE(listener->waitForState(all, from, failed));
  EXPECT_FALSE(failed.converged);
  EXPECT_FALSE(failed.message.empty());
  EXPECT_NE(failed.message.find("extensible"), std::string::npos) << failed.message;
  EXPECT_EQ(failed.backbone, good.backbone);
  EXPECT_EQ(failed.tip_pose, good.tip_pose);
  EXPECT_TRUE(listener->waitForMarkers([&](const visualization_msgs::MarkerArray& a) {
    return a.markers.size() == 6 && a.markers[5].color.r > a.markers[5].color.g;
  })) << "the tip marker does not show the failure";

  // Republished states keep saying so until the next good command, which solves normally again.
  kt_msgs::LimbState later;
  ros::Duration(0.3).sleep();
  ASSERT_TRUE(listener->waitForState(all, listener->stateCount() - 1, later));
  EXPECT_FALSE(later.converged);
  commandAndCompare(0.0, 2.0, 0.0, 0.0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_limb_sim_node");
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(2);
  spinner.start();
  Expected e;
  e.load();
  Listener l;
  expected = &e;
  listener = &l;
  simulator_up = l.waitForSimulator();
  const int result = RUN_ALL_TESTS();
  listener = nullptr;
  expected = nullptr;
  spinner.stop();
  ros::shutdown();
  return result;
}
