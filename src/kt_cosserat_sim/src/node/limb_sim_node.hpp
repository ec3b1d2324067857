// The simulated limb's ROS side (tendon commands in; limb state, tip pose, tf, markers and the sensor-like outputs
// out; limb_sim_node.cpp), shared by the limb_sim_node executable and its nodelet.
#pragma once

#include <ros/node_handle.h>

#include <memory>

namespace kt_cosserat_sim {
namespace limb_sim {

class LimbSimNode {
 public:
  /// Loads and validates the private parameters (private_nh) and the URDF (nh's robot_description), solves the rest
  /// shape, then advertises and subscribes on nh; throws with the reason when any of it fails.
  LimbSimNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  ~LimbSimNode();
  LimbSimNode(const LimbSimNode&) = delete;
  LimbSimNode& operator=(const LimbSimNode&) = delete;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
