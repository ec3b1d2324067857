// The inverse-kinematics node's ROS side (goals, limb states, commands, results, diagnostics; the goal policy is
// described in inverse_node.cpp), shared by the kt_inverse_node executable and its nodelet.
#pragma once

#include <ros/node_handle.h>

#include <memory>

namespace kt_inverse {
namespace inverse_node {

struct InverseNodeParameters;

class InverseNode {
 public:
  /// Advertises and subscribes on nh (topics) and private_nh (services); runs on their callback queue.
  InverseNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const InverseNodeParameters& params);
  ~InverseNode();
  InverseNode(const InverseNode&) = delete;
  InverseNode& operator=(const InverseNode&) = delete;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace inverse_node
}  // namespace kt_inverse
