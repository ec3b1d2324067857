// The limb's mount and nominal shape from its URDF (robot_description), read with urdfdom. ROS-free.
//
// Expected tree: world_frame -> ... -> base_frame -> ... -> tip_frame. Every joint from world_frame to base_frame is
// the mount and must be fixed; the joints from base_frame to tip_frame (fixed or floating) give the nominal, straight
// shape: tip_frame at (L, 0, 0) of base_frame with the same orientation. The tendons may be joints too: the
// prismatic joints whose parent is base_frame (parseTendonJoints), whose names name the tendons in JointState.
#pragma once

#include "kt_cosserat_sim/limb_parameters.hpp"

#include <Eigen/Geometry>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace limb_sim {

class DescriptionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LimbDescription {
  std::string robot_name;
  Eigen::Isometry3d world_T_base = Eigen::Isometry3d::Identity();  // the mount: pose of base_frame in world_frame
  Eigen::Isometry3d base_T_tip = Eigen::Isometry3d::Identity();    // the nominal shape: tip_frame in base_frame
  double nominalLength() const { return base_T_tip.translation().x(); }
};

// Throws DescriptionError naming the problem: malformed URDF (with urdfdom's own message), a frame that is not a
// link, a frame that is not below the other, a mount joint that is not fixed.
LimbDescription parseLimbDescription(const std::string& urdf_xml, const std::string& world_frame,
                                     const std::string& base_frame, const std::string& tip_frame);

// Throws DescriptionError when the nominal shape is not straight along +x of base_frame or its length differs from
// `length` by more than `tolerance` metres.
void checkNominalShape(const LimbDescription& description, double length, double tolerance = 1e-6);

// A tendon as a joint of the URDF. Its name is the tendon's name in sensor_msgs/JointState (joint_states,
// kt/tendon_states, kt/tendon_command_joint_states); its child link is a tf frame at the joint's origin.
struct TendonJoint {
  std::string name;
  std::string link;
  Eigen::Isometry3d base_T_link = Eigen::Isometry3d::Identity();  // the joint's origin in base_frame
};

// The names of tendons 1..4 when the URDF has no tendon joints: the load cells' convention (limb_state_assembler's
// default tendon_names, kt_calibrate's JointState input).
inline const std::array<std::string, kTendonCount> kDefaultTendonNames = {"tendon1", "tendon2", "tendon3", "tendon4"};

// The tendon joints of the URDF, in the model's tendon order: the prismatic joints whose parent link is base_frame,
// tendon i being the one whose origin lies at angle tendon_angles[i] about +x of base_frame, from +y (the limb
// file's geometry/tendon_angles). Empty when there is none. Throws DescriptionError for a malformed URDF, a
// base_frame that is not a link, a number of such joints other than 0 or kTendonCount, an origin on the rod's axis,
// or joints that do not match the tendon angles one to one within `tolerance` rad.
std::vector<TendonJoint> parseTendonJoints(const std::string& urdf_xml, const std::string& base_frame,
                                           const std::array<double, kTendonCount>& tendon_angles,
                                           double tolerance = 1e-3);

// The JointState names of tendons 1..4: the joints' (parseTendonJoints), or kDefaultTendonNames without joints.
std::array<std::string, kTendonCount> tendonNames(const std::vector<TendonJoint>& joints);

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
