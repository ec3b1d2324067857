// rostest node of limb_state_assembler.test: the assembler alone, fed by this test with kt_msgs/TendonForces
// tensions (tension_source tendon_forces) and tips in `world` (a static transform world -> limb_base broadcast
// here, tip_offset in the marker's frame): the published state is the tip in limb_base with the offset, the paired
// tensions and the tip's stamp; with the tips stopped, no state is published and /diagnostics warns.
#include "kt_cosserat_sim/testing/rostest_support.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <Eigen/Geometry>

#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace {

bool waitFor(const std::function<bool()>& condition, double seconds) {
  return kt_cosserat_sim::rostest::waitFor(condition, ros::Duration(seconds));
}

struct Received {
  std::mutex mutex;
  std::vector<kt_msgs::LimbState> states;
  std::vector<std::pair<ros::Time, diagnostic_msgs::DiagnosticStatus>> reports;
};

// limb_base in world, as a static transform.
geometry_msgs::TransformStamped mountTransform(const Eigen::Isometry3d& world_T_base) {
  geometry_msgs::TransformStamped mount;
  mount.header.stamp = ros::Time::now();
  mount.header.frame_id = "world";
  mount.child_frame_id = "limb_base";
  mount.transform.translation.x = world_T_base.translation().x();
  mount.transform.translation.y = world_T_base.translation().y();
  mount.transform.translation.z = world_T_base.translation().z();
  const Eigen::Quaterniond q(world_T_base.linear());
  mount.transform.rotation.w = q.w();
  mount.transform.rotation.x = q.x();
  mount.transform.rotation.y = q.y();
  mount.transform.rotation.z = q.z();
  return mount;
}

// One sample, tensions and a tip in world of one stamp: the tensions carry `index` in tendon 4, so that a state
// shows which sample it paired. Returns the stamp.
ros::Time publishSample(ros::Publisher& tension_pub, ros::Publisher& tip_pub, const Eigen::Vector3d& marker_in_world,
                        double index) {
  const ros::Time stamp = ros::Time::now();
  kt_msgs::TendonForces forces;
  forces.header.stamp = stamp;
  forces.tension = {1.0, 2.0, 3.0, index};
  tension_pub.publish(forces);
  geometry_msgs::PoseStamped tip;
  tip.header.stamp = stamp;
  tip.header.frame_id = "world";
  tip.pose.position.x = marker_in_world.x();
  tip.pose.position.y = marker_in_world.y();
  tip.pose.position.z = marker_in_world.z();
  tip.pose.orientation.w = 1.0;
  tip_pub.publish(tip);
  ros::Duration(0.01).sleep();
  return stamp;
}

TEST(AssemblerNode, PairsTendonForcesWithTipsFromAnotherFrame) {
  ros::NodeHandle nh;
  Received received;
  ros::Subscriber state_sub = nh.subscribe<kt_msgs::LimbState>("kt/limb_state", 1000, [&](const auto& msg) {
    std::lock_guard<std::mutex> lock(received.mutex);
    received.states.push_back(*msg);
  });
  ros::Subscriber diagnostics_sub =
      nh.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 100, [&](const auto& msg) {
        std::lock_guard<std::mutex> lock(received.mutex);
        for (const auto& s : msg->status) {
          if (s.name == "/limb_state_assembler: sensor inputs") received.reports.emplace_back(ros::Time::now(), s);
        }
      });
  ros::Publisher tip_pub = nh.advertise<geometry_msgs::PoseStamped>("kt/mocap/tip", 100);
  ros::Publisher tension_pub = nh.advertise<kt_msgs::TendonForces>("kt/tendon_forces", 100);

  // limb_base is 1 m above world and turned by +90 deg about world's z.
  const Eigen::Isometry3d world_T_base =
      Eigen::Translation3d(0.0, 0.0, 1.0) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  tf2_ros::StaticTransformBroadcaster broadcaster;
  broadcaster.sendTransform(mountTransform(world_T_base));

  ASSERT_TRUE(waitFor([&] { return tip_pub.getNumSubscribers() > 0 && tension_pub.getNumSubscribers() > 0; }, 30.0));

  const Eigen::Vector3d marker_in_world(0.2, 0.1, 0.5);  // marker axes = world axes (identity orientation)
  const Eigen::Vector3d offset(0.0, 0.0, 0.01);          // ~tip_offset of the test file
  const Eigen::Vector3d expected = world_T_base.inverse() * (marker_in_world + offset);
  auto publish = [&](double index) { return publishSample(tension_pub, tip_pub, marker_in_world, index); };
  auto states = [&] {
    std::lock_guard<std::mutex> lock(received.mutex);
    return received.states.size();
  };
  // Warm-up samples (index 99) until one comes through: the assembler's tf listener has the mount by then.
  ASSERT_TRUE(waitFor(
      [&] {
        publish(99.0);
        return states() > 0;
      },
      30.0));
  const std::size_t warm_up = states();
  std::vector<ros::Time> stamps;
  for (int k = 0; k < 50; ++k) stamps.push_back(publish(k));
  ASSERT_TRUE(waitFor([&] { return states() >= warm_up + 45; }, 5.0)) << "fewer than 45 of 50 samples paired";
  {
    std::lock_guard<std::mutex> lock(received.mutex);
    for (const kt_msgs::LimbState& s : received.states) {
      EXPECT_EQ(s.header.frame_id, "limb_base");
      const Eigen::Vector3d tip(s.tip_pose.position.x, s.tip_pose.position.y, s.tip_pose.position.z);
      EXPECT_NEAR((tip - expected).norm(), 0.0, 1e-9) << tip.transpose();
      // The tensions of the same sample: tendon 4 carries the sample's index, the stamp is that sample's.
      const int k = static_cast<int>(s.tension[3]);
      if (k == 99) continue;
      ASSERT_GE(k, 0);
      ASSERT_LT(k, 50);
      EXPECT_EQ(s.header.stamp, stamps[k]);
      EXPECT_EQ(s.tension[0], 1.0);
      EXPECT_TRUE(s.converged);
      EXPECT_TRUE(s.backbone.empty());
    }
  }

  // Tensions only: nothing pairs, and the report says why.
  const ros::Time stopped = ros::Time::now();
  std::size_t before = 0;
  {
    std::lock_guard<std::mutex> lock(received.mutex);
    before = received.states.size();
  }
  const bool warned = waitFor(
      [&] {
        kt_msgs::TendonForces forces;
        forces.header.stamp = ros::Time::now();
        forces.tension = {1.0, 1.0, 1.0, 1.0};
        tension_pub.publish(forces);
        ros::Duration(0.01).sleep();
        std::lock_guard<std::mutex> lock(received.mutex);
        for (const auto& [at, status] : received.reports) {
          if (at > stopped && status.level == diagnostic_msgs::DiagnosticStatus::WARN &&
              status.message.find("no limb state published for") != std::string::npos) {
            return true;
          }
        }
        return false;
      },
      5.0);
  EXPECT_TRUE(warned) << "no /diagnostics WARN about the missing tip";
  std::lock_guard<std::mutex> lock(received.mutex);
  EXPECT_EQ(received.states.size(), before) << "a state without a tip";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_assembler_node");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
