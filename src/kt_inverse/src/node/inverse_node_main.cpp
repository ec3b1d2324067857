// kt_inverse_node: the inverse-kinematics node as an executable (inverse_node.hpp; the nodelet is
// inverse_nodelet.cpp).
#include "inverse_node.hpp"
#include "inverse_node_parameters.hpp"

#include <ros/ros.h>

#include <exception>

int main(int argc, char** argv) {
  ros::init(argc, argv, "kt_inverse_node");
  // The first NodeHandle starts roscpp, which installs its SIGINT handler before it waits for the master. The
  // start-up blocks on nothing else a signal cannot end (the master calls retry only while ros::ok(); the model file
  // is refused unless regular, without a blocking open), so SIGINT ends it; the checks skip the rest of it then.
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    if (!ros::ok()) return 0;
    const kt_inverse::inverse_node::InverseNodeParameters params = kt_inverse::inverse_node::loadFromROS(private_nh);
    if (!ros::ok()) return 0;
    kt_inverse::inverse_node::InverseNode node(nh, private_nh, params);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("kt_inverse_node: %s", e.what());
    return 1;
  }
  return 0;
}
