#include "kt_cosserat_sim/tendon_joint_state.hpp"

#include <ros/console.h>

namespace kt_cosserat_sim {
namespace limb_sim {

std::vector<TendonJoint> readTendonJoints(const ros::NodeHandle& nh, const std::string& base_frame,
                                          const std::array<double, kTendonCount>& tendon_angles, const char* node) {
  std::string urdf_xml;
  if (!nh.getParam("robot_description", urdf_xml)) {
    ROS_INFO("%s: %s is not set: the tendons' joint names are tendon1..tendon4", node,
             nh.resolveName("robot_description").c_str());
    return {};
  }
  std::vector<TendonJoint> joints = parseTendonJoints(urdf_xml, base_frame, tendon_angles);
  if (joints.empty()) {
    ROS_INFO("%s: robot_description has no tendon joints (prismatic joints below %s): they are named tendon1..tendon4",
             node, base_frame.c_str());
  }
  return joints;
}

sensor_msgs::JointState toJointState(const std::array<std::string, kTendonCount>& names, const Tensions& tension,
                                     const ros::Time& stamp) {
  sensor_msgs::JointState msg;
  msg.header.stamp = stamp;
  msg.name.assign(names.begin(), names.end());
  msg.effort.assign(tension.data(), tension.data() + kTendonCount);
  return msg;
}

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
