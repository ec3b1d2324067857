// Polling wait of the node rostests: the harnesses' callbacks run on an AsyncSpinner, so the test thread only
// checks a condition until it holds or the timeout passes.
#pragma once

#include <ros/ros.h>

#include <functional>

namespace kt_inverse {
namespace test {

inline bool waitFor(const std::function<bool()>& condition, ros::Duration timeout) {
  const ros::Time end = ros::Time::now() + timeout;
  while (ros::ok() && ros::Time::now() < end) {
    if (condition()) return true;
    ros::Duration(0.01).sleep();
  }
  return condition();
}

}  // namespace test
}  // namespace kt_inverse
