// The limb's mount and nominal shape from its URDF (robot_description), read with urdfdom. ROS-free.
//
// Expected tree: world_frame -> ... -> base_frame -> ... -> tip_frame. Every joint from world_frame to base_frame is
// the mount and must be fixed; the joints from base_frame to tip_frame (fixed or floating) give the nominal, straight
// shape: tip_frame at (L, 0, 0) of base_frame with the same orientation.
#pragma once

#include <Eigen/Geometry>

#include <stdexcept>
#include <string>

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

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
