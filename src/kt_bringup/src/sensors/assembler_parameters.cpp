#include "assembler_parameters.hpp"

#include <ros/console.h>
#include <ros/node_handle.h>

#include <sstream>
#include <vector>

namespace kt_bringup {
namespace sensors {

const char* toString(TensionSource source) {
  return source == TensionSource::kTendonForces ? "tendon_forces" : "joint_state";
}

std::optional<std::string> AssemblerParameters::validate() const {
  if (auto problem = sensors::validate(options)) return problem;
  if (!(tf_timeout >= 0.0 && tf_timeout <= 0.1)) {
    std::ostringstream out;
    out << "tf_timeout = " << tf_timeout << " s must be in [0, 0.1]: the callback must not block for long";
    return out.str();
  }
  if (queue_size < 1 || queue_size > 1000) {
    return "queue_size = " + std::to_string(queue_size) + " must be in [1, 1000]";
  }
  return std::nullopt;
}

AssemblerParameters loadFromROS(const ros::NodeHandle& private_nh) {
  AssemblerParameters p;
  AssemblerOptions& o = p.options;
  kt_cosserat_sim::ros_params::Reader r(private_nh);
  r.get("base_frame", o.base_frame);
  double offset[3] = {o.tip_offset.x(), o.tip_offset.y(), o.tip_offset.z()};
  r.getArray("tip_offset", offset);
  o.tip_offset = Eigen::Vector3d(offset[0], offset[1], offset[2]);
  std::string source = toString(o.tension_source);
  r.get("tension_source", source);
  if (source == "joint_state") {
    o.tension_source = TensionSource::kJointState;
  } else if (source == "tendon_forces") {
    o.tension_source = TensionSource::kTendonForces;
  } else {
    throw ParameterError("parameter " + private_nh.resolveName("tension_source") + " = '" + source +
                         "' must be 'joint_state' or 'tendon_forces'");
  }
  std::vector<std::string> names(o.tendon_names.begin(), o.tendon_names.end());
  r.get("tendon_names", names);
  if (names.size() != o.tendon_names.size()) {
    throw ParameterError("parameter " + private_nh.resolveName("tendon_names") + " must have 4 entries, has " +
                         std::to_string(names.size()));
  }
  for (std::size_t i = 0; i < names.size(); ++i) o.tendon_names[i] = names[i];
  r.get("max_interval", o.max_interval);
  r.get("max_age", o.max_age);
  r.get("max_tip_distance", o.max_tip_distance);
  r.get("max_tension", o.max_tension);
  r.get("tf_timeout", p.tf_timeout);
  r.get("queue_size", p.queue_size);
  for (const std::string& key : r.unknownKeys()) {
    ROS_WARN("limb_state_assembler: ignoring unknown parameter %s (typo?)", key.c_str());
  }
  if (auto problem = p.validate()) throw ParameterError("invalid parameters: " + *problem);
  return p;
}

}  // namespace sensors
}  // namespace kt_bringup
