#include "end_parent_launch.hpp"

#include <ros/ros.h>

#include <signal.h>
#include <unistd.h>

#include <fstream>
#include <iterator>

namespace kt_bringup {

bool endParentLaunch(const std::string& node) {
  const pid_t parent = getppid();
  std::ifstream cmdline("/proc/" + std::to_string(parent) + "/cmdline", std::ios::binary);
  const std::string command((std::istreambuf_iterator<char>(cmdline)), std::istreambuf_iterator<char>());
  if (command.find("roslaunch") == std::string::npos) {
    ROS_WARN("%s: ~end_launch: the parent process %d is not roslaunch; the launch goes on", node.c_str(),
             static_cast<int>(parent));
    return false;
  }
  ROS_INFO("%s: done; ending the launch (SIGINT to roslaunch, as Ctrl-C)", node.c_str());
  if (kill(parent, SIGINT) != 0) {
    ROS_WARN("%s: could not signal roslaunch (pid %d)", node.c_str(), static_cast<int>(parent));
    return false;
  }
  return true;
}

void waitForLaunchShutdown(double timeout) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < end) ros::WallDuration(0.05).sleep();
}

}  // namespace kt_bringup
