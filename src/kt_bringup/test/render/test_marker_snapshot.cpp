// rostest node for marker_snapshot.test: snapshots of the straight limb and of the limb bent by tendon 1, taken
// through marker_snapshot_node's ~snapshot service, show the rod along the backbone that limb_sim_node reports
// (projected with the renderer's own camera maths) and differ from each other.
#include "image_difference.hpp"
#include "offscreen_renderer.hpp"

#include <gtest/gtest.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include <cmath>
#include <filesystem>
#include <mutex>
#include <optional>

using namespace kt_bringup::render;
using kt_common::Image;
using kt_common::Rgb;

namespace {

std::mutex mutex;
std::optional<kt_msgs::LimbState> latest;
std::string snapshot_node;

void onState(const kt_msgs::LimbState& s) {
  std::lock_guard<std::mutex> lock(mutex);
  latest = s;
}

// The state once `accept` holds for it, or nullopt after `timeout` seconds.
template <class Accept>
std::optional<kt_msgs::LimbState> waitForState(Accept accept, double timeout) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < end) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (latest && accept(*latest)) return latest;
    }
    ros::WallDuration(0.05).sleep();
  }
  return std::nullopt;
}

// The snapshot node's camera, from its parameters (the defaults where it has none).
Camera snapshotCamera() {
  Camera c;
  ros::NodeHandle pnh(snapshot_node);
  pnh.param("width", c.width, c.width);
  pnh.param("height", c.height, c.height);
  return c;
}

Image takeSnapshot(const std::string& keep_as) {
  std_srvs::Trigger call;
  EXPECT_TRUE(ros::service::call(snapshot_node + "/snapshot", call)) << "no service " << snapshot_node << "/snapshot";
  EXPECT_TRUE(call.response.success) << call.response.message;
  const std::filesystem::path png = call.response.message;
  const std::filesystem::path copy = png.parent_path() / keep_as;
  std::filesystem::copy_file(png, copy, std::filesystem::copy_options::overwrite_existing);
  std::cout << "snapshot: " << copy.string() << std::endl;
  return kt_common::readPng(copy.string());
}

bool isBackground(Rgb c) {
  const Rgb bg = RenderOptions{}.background;
  return std::abs(c.r - bg.r) < 8 && std::abs(c.g - bg.g) < 8 && std::abs(c.b - bg.b) < 8;
}

Rgb at(const Image& image, const Camera& camera, const geometry_msgs::Point& p) {
  const auto px = project(camera, Eigen::Vector3d(p.x, p.y, p.z));
  EXPECT_TRUE(px);
  return px ? image.pixel(static_cast<int>(std::lround(px->x())), static_cast<int>(std::lround(px->y())))
            : RenderOptions{}.background;
}

// The rod's pixels (not the background) along the backbone, away from its two ends.
void expectRodAlong(const Image& image, const Camera& camera, const kt_msgs::LimbState& state) {
  ASSERT_GT(state.backbone.size(), 10u);
  for (std::size_t k = 2; k + 2 < state.backbone.size(); k += 4) {
    EXPECT_FALSE(isBackground(at(image, camera, state.backbone[k]))) << "backbone node " << k;
  }
}

}  // namespace

TEST(MarkerSnapshot, ShowsTheStraightAndTheBentLimb) {
  ros::NodeHandle nh;
  ros::Subscriber sub = nh.subscribe("kt/limb_state", 10, onState);
  ros::Publisher pub = nh.advertise<kt_msgs::TendonForces>("kt/tendon_command", 1, true);
  ASSERT_TRUE(ros::service::waitForService(snapshot_node + "/snapshot", ros::Duration(60.0)));
  const Camera camera = snapshotCamera();

  const auto straight = waitForState([](const kt_msgs::LimbState& s) { return s.tension[0] == 0.0; }, 30.0);
  ASSERT_TRUE(straight) << "no kt/limb_state of the straight limb";
  ros::WallDuration(0.5).sleep();  // the latched markers reach the snapshot node too
  const Image straight_png = takeSnapshot("straight.png");
  ASSERT_EQ(straight_png.width(), camera.width);
  ASSERT_EQ(straight_png.height(), camera.height);
  expectRodAlong(straight_png, camera, *straight);

  kt_msgs::TendonForces command;
  command.tension = {6.0, 0.0, 0.0, 0.0};
  pub.publish(command);
  const auto bent = waitForState([](const kt_msgs::LimbState& s) { return s.tension[0] == 6.0; }, 30.0);
  ASSERT_TRUE(bent) << "limb_sim_node did not answer the tendon command";
  ASSERT_TRUE(bent->converged) << bent->message;
  ros::WallDuration(0.5).sleep();
  const Image bent_png = takeSnapshot("bent.png");
  expectRodAlong(bent_png, camera, *bent);

  EXPECT_GT(differingShare(straight_png, bent_png), 0.02);
  // The tip has moved: where the straight tip was, the bent picture shows the background.
  EXPECT_TRUE(isBackground(at(bent_png, camera, straight->tip_pose.position)));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_marker_snapshot");
  ros::NodeHandle pnh("~");
  pnh.param<std::string>("snapshot_node", snapshot_node, "/marker_snapshot");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
