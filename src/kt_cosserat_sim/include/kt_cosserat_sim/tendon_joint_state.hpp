// The four tendons as sensor_msgs/JointState, for the tools that plot or record joints (rqt_plot, PlotJuggler,
// rosbag): limb_sim_node publishes the applied tensions on joint_states, kt_inverse_node the commanded ones on
// kt/tendon_command_joint_states. Names are the URDF's tendon joints (limb_description.hpp, parseTendonJoints).
#pragma once

#include "kt_cosserat_sim/limb_description.hpp"

#include "kt_cosserat_sim/limb_parameters.hpp"

#include <ros/node_handle.h>
#include <ros/time.h>
#include <sensor_msgs/JointState.h>

#include <array>
#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace limb_sim {

// The tendon joints of the URDF in `nh`'s robot_description (parseTendonJoints with `base_frame` and the limb's
// `tendon_angles`); empty, said in the log by `node`, when robot_description is not set or has no tendon joints
// (JointState then names them kDefaultTendonNames). Throws DescriptionError as parseTendonJoints does.
std::vector<TendonJoint> readTendonJoints(const ros::NodeHandle& nh, const std::string& base_frame,
                                          const std::array<double, kTendonCount>& tendon_angles, const char* node);

// Tendon i's tension (N) as the effort of joint names[i]; no position or velocity (a tendon's excursion is not
// modelled). Stamped `stamp`, no frame (JointState's convention).
sensor_msgs::JointState toJointState(const std::array<std::string, kTendonCount>& names, const Tensions& tension,
                                     const ros::Time& stamp);

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
