#include "kt_cosserat_sim/limb_description.hpp"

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

urdf::ModelInterfaceSharedPtr parseModel(const std::string& urdf_xml) {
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
  return model;
}

// |a - b| wrapped to [0, pi].
double angleBetween(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * M_PI)); }

}  // namespace

LimbDescription parseLimbDescription(const std::string& urdf_xml, const std::string& world_frame,
                                     const std::string& base_frame, const std::string& tip_frame) {
  const urdf::ModelInterfaceSharedPtr model = parseModel(urdf_xml);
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

std::vector<TendonJoint> parseTendonJoints(const std::string& urdf_xml, const std::string& base_frame,
                                           const std::array<double, kTendonCount>& tendon_angles, double tolerance) {
  const urdf::ModelInterfaceSharedPtr model = parseModel(urdf_xml);
  const urdf::LinkConstSharedPtr base = model->getLink(base_frame);
  if (!base)
    throw DescriptionError("robot_description (robot '" + model->getName() + "') has no link '" + base_frame + "'");
  std::vector<TendonJoint> found;
  for (const urdf::JointSharedPtr& joint : base->child_joints) {
    if (joint->type != urdf::Joint::PRISMATIC) continue;
    found.push_back({joint->name, joint->child_link_name, toIsometry(joint->parent_to_joint_origin_transform)});
  }
  if (found.empty()) return found;
  if (found.size() != kTendonCount) {
    throw DescriptionError("robot_description: " + std::to_string(found.size()) + " prismatic joints below '" +
                           base_frame + "' (the tendons); there must be " + std::to_string(kTendonCount) + " or none");
  }
  std::vector<TendonJoint> ordered(kTendonCount);
  std::vector<bool> taken(kTendonCount, false);
  for (const TendonJoint& joint : found) {
    const Eigen::Vector3d origin = joint.base_T_link.translation();
    std::ostringstream out;
    out.precision(9);
    if (std::hypot(origin.y(), origin.z()) < 1e-9) {
      out << "robot_description: tendon joint '" << joint.name << "' has its origin on the axis of '" << base_frame
          << "'; it must lie off the axis at its tendon's angle";
      throw DescriptionError(out.str());
    }
    const double angle = std::atan2(origin.z(), origin.y());
    int tendon = -1;
    for (int i = 0; i < kTendonCount; ++i) {
      if (angleBetween(angle, tendon_angles[i]) <= tolerance) tendon = i;
    }
    if (tendon < 0 || taken[tendon]) {
      out << "robot_description: tendon joint '" << joint.name << "' lies at " << angle << " rad about +x of '"
          << base_frame << "' (from +y), where " << (tendon < 0 ? "no tendon of the limb is" : "another joint is")
          << " (geometry/tendon_angles: " << tendon_angles[0] << ", " << tendon_angles[1] << ", " << tendon_angles[2]
          << ", " << tendon_angles[3] << " rad)";
      throw DescriptionError(out.str());
    }
    taken[tendon] = true;
    ordered[tendon] = joint;
  }
  return ordered;
}

std::array<std::string, kTendonCount> tendonNames(const std::vector<TendonJoint>& joints) {
  if (joints.size() != kTendonCount) return kDefaultTendonNames;
  std::array<std::string, kTendonCount> names;
  for (int i = 0; i < kTendonCount; ++i) names[i] = joints[i].name;
  return names;
}

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
