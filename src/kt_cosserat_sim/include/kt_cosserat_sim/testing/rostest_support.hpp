// Shared pieces of the rostest nodes of the packages (here, kt_inverse, kt_bringup): the harnesses' callbacks run
// on an AsyncSpinner, so the test thread only polls a condition until it holds or the timeout passes; and the main of a
// rostest node whose tests share one harness.
#pragma once

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <functional>
#include <memory>

namespace kt_cosserat_sim {
namespace rostest {

inline bool waitFor(const std::function<bool()>& condition, ros::Duration timeout) {
  const ros::Time end = ros::Time::now() + timeout;
  while (ros::ok() && ros::Time::now() < end) {
    if (condition()) return true;
    ros::Duration(0.01).sleep();
  }
  return condition();
}

// Initialises gtest and ROS as `node_name`, spins two callback threads, builds `harness` (its subscriptions need
// the node) before the tests and destroys it before the spinner stops; returns RUN_ALL_TESTS()'s status.
template <typename Harness>
int runWithHarness(int argc, char** argv, const char* node_name, std::unique_ptr<Harness>& harness) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, node_name);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  harness = std::make_unique<Harness>();
  const int result = RUN_ALL_TESTS();
  harness.reset();
  return result;
}

}  // namespace rostest
}  // namespace kt_cosserat_sim
