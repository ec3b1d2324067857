// limb_sim_node: the simulated limb as an executable (limb_sim_node.hpp; the nodelet is limb_sim_nodelet.cpp).
#include "limb_sim_node.hpp"
#include "kt_cosserat_sim/limb_sim_parameters.hpp"

#include <ros/ros.h>

#include <exception>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  using namespace kt_cosserat_sim::limb_sim;
  if (argc == 2 && std::string(argv[1]) == "--print-defaults") {
    std::cout << toYaml(LimbSimParameters{});  // a starting point for a parameter file
    return 0;
  }
  ros::init(argc, argv, "limb_sim_node");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    LimbSimNode node(nh, private_nh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("limb_sim_node: %s", e.what());
    return 1;
  }
  return 0;
}
