#include "limb_description.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <sstream>
#include <vector>

namespace kt_cosserat_sim {
namespace limb_sim {
namespace {

// Collects what urdfdom reports through console_bridge while it parses, so that the error can say why.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

class ScopedHandler {
 public:
  explicit ScopedHandler(console_bridge::OutputHandler* handler) { console_bridge::useOutputHandler(handler); }
  ~ScopedHandler() { console_bridge::restorePreviousOutputHandler(); }
  ScopedHandler(const ScopedHandler&) = delete;
  ScopedHandler& operator=(const ScopedHandler&) = delete;
};

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  T.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return T;
}

const char* jointTypeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

// Pose of `descendant` in `ancestor` at the joints' origins (zero joint positions), walking up from descendant.
// `allow_floating` admits floating joints (the nominal pose of a moving frame); all others must be fixed.
Eigen::Isometry3d chainTransform(const urdf::ModelInterface& model, const std::string& ancestor,
                                 const std::string& descendant, bool allow_floating, const char* what) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  urdf::LinkConstSharedPtr link = model.getLink(descendant);
  while (link && link->name != ancestor) {
    const urdf::JointSharedPtr& joint = link->parent_joint;
    if (!joint) {
      throw DescriptionError("robot_description: link '" + descendant + "' is not below link '" + ancestor + "' (" +
                             what + ")");
    }
    const bool ok = joint->type == urdf::Joint::FIXED || (allow_floating && joint->type == urdf::Joint::FLOATING);
    if (!ok) {
      throw DescriptionError(std::string("robot_description: joint '") + joint->name + "' (" + what + ") is " +
                             jointTypeName(joint->type) + "; it must be fixed" +
                             (allow_floating ? " or floating" : ""));
    }
    T = toIsometry(joint->parent_to_joint_origin_transform) * T;
    link = link->getParent();
  }
  if (!link) {
    throw DescriptionError("robot_description: link '" + descendant + "' is not below link '" + ancestor + "' (" +
                           what + ")");
  }
  return T;
}

}  // namespace

LimbDescription parseLimbDescription(const std::string& urdf_xml, const std::string& world_frame,
                                     const std::string& base_frame, const std::string& tip_frame) {
  if (urdf_xml.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw DescriptionError("robot_description is empty");
  }
  CollectingHandler handler;
  urdf::ModelInterfaceSharedPtr model;
  {
    ScopedHandler scoped(&handler);
    model = urdf::parseURDF(urdf_xml);
  }
  if (!model) {
    throw DescriptionError("robot_description is not a valid URDF" +
                           (handler.text().empty() ? std::string() : ": " + handler.text()));
  }
  for (const std::string& frame : {world_frame, base_frame, tip_frame}) {
    if (!model->getLink(frame)) {
      throw DescriptionError("robot_description (robot '" + model->getName() + "') has no link '" + frame + "'");
    }
  }
  LimbDescription description;
  description.robot_name = model->getName();
  description.world_T_base = chainTransform(*model, world_frame, base_frame, false, "the mount");
  description.base_T_tip = chainTransform(*model, base_frame, tip_frame, true, "the nominal shape");
  return description;
}

void checkNominalShape(const LimbDescription& description, double length, double tolerance) {
  const Eigen::Vector3d t = description.base_T_tip.translation();
  const double angle = Eigen::AngleAxisd(description.base_T_tip.linear()).angle();
  std::ostringstream out;
  out.precision(9);
  if (std::abs(t.y()) > tolerance || std::abs(t.z()) > tolerance || std::abs(angle) > tolerance) {
    out << "robot_description: the nominal shape must be straight along +x of the base, but the tip is at (" << t.x()
        << ", " << t.y() << ", " << t.z() << ") m, rotated by " << angle << " rad";
    throw DescriptionError(out.str());
  }
  if (std::abs(t.x() - length) > tolerance) {
    out << "robot_description: nominal length " << t.x() << " m (tip x in the base frame) differs from parameter "
        << "geometry/length = " << length << " m";
    throw DescriptionError(out.str());
  }
}

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
