// limb_sim_node: the simulated limb. A thin ROS adapter over the kt_cosserat_sim library: tendon commands in,
// the solved shape out as a LimbState, the tip pose, tf and rviz markers. Everything that builds messages lives in
// limb_state_conversions.cpp and rod_markers.cpp; parameters in limb_sim_parameters.cpp; the URDF in
// limb_description.cpp; the optional sensor-like outputs (mocap tip, tendon tensions) in sensor_outputs.cpp.
#include "limb_sim_node.hpp"

#include "kt_cosserat_sim/limb_description.hpp"
#include "kt_cosserat_sim/limb_sim_parameters.hpp"
#include "limb_sim_reconfigure.hpp"
#include "limb_state_conversions.hpp"
#include "rod_markers.hpp"
#include "kt_cosserat_sim/sensor_outputs.hpp"
#include "kt_cosserat_sim/tendon_joint_state.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <boost/make_shared.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

namespace kt_cosserat_sim {
namespace limb_sim {
namespace {

std::string describe(const Tensions& T) {
  std::ostringstream out;
  out << "(" << T(0) << ", " << T(1) << ", " << T(2) << ", " << T(3) << ") N";
  return out.str();
}

}  // namespace

class LimbSimNode::Impl {
 public:
  Impl(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const LimbSimParameters& params,
       const LimbDescription& description)
      : params_(params),
        description_(description),
        solver_(makeForwardSolver(params.model, params.solver, params.solver_kind)),
        tendon_joints_(readTendonJoints(nh, params.base_frame, params.model.geometry.tendon_angle, "limb_sim_node")),
        tendon_names_(tendonNames(tendon_joints_)) {
    marker_options_.tube_sides = params_.tube_sides;
    warnOnGravityMismatch();

    shape_ = solver_->solve(Tensions::Zero());
    if (!shape_.converged) {
      throw std::runtime_error(std::string("the rest shape (all tensions 0) did not solve: ") +
                               toString(shape_.status) + ": " + shape_.message);
    }
    attempt_ = shape_;

    state_pub_ = nh.advertise<kt_msgs::LimbState>("kt/limb_state", 10, true);
    tip_pub_ = nh.advertise<geometry_msgs::PoseStamped>("kt/tip_pose", 10, true);
    marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("kt/markers", 1, true);

    std_msgs::Header mount_header;
    mount_header.stamp = ros::Time::now();
    mount_header.frame_id = params_.world_frame;
    static_broadcaster_.sendTransform(toTransform(description_.world_T_base, mount_header, params_.base_frame));
    // The tendon joints' links at their origins (no excursion is modelled), so that a RobotModel finds every link.
    mount_header.frame_id = params_.base_frame;
    for (const TendonJoint& joint : tendon_joints_) {
      static_broadcaster_.sendTransform(toTransform(joint.base_T_link, mount_header, joint.link));
    }
    if (params_.joint_states) joint_state_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);

    publishState();
    publishMarkers();
    command_sub_ = nh.subscribe("kt/tendon_command", 10, &Impl::onCommand, this, ros::TransportHints().tcpNoDelay());
    // Stopped at rate 0; the live parameters start, stop and retime it.
    timer_ = nh.createTimer(republishPeriod(), &Impl::onTimer, this, false, params_.publish_rate > 0.0);
    startSensorOutputs(nh);
    const Eigen::Vector3d tip = shape_.tipPosition();
    ROS_INFO(
        "limb_sim_node: L = %.4g m, %d nodes, %s solver, %s axial law, gravity %.4g m/s^2, max tension %.4g N; "
        "rest tip (%.6f, %.6f, %.6f) m in %s; listening on %s, republishing at %.4g Hz",
        params_.model.geometry.length, params_.solver.nodes, toString(params_.solver_kind),
        toString(params_.model.axial_law), params_.model.environment.gravity, params_.model.max_tension, tip.x(),
        tip.y(), tip.z(), params_.base_frame.c_str(), command_sub_.getTopic().c_str(), params_.publish_rate);
    reconfigure_ = std::make_unique<LimbSimReconfigure>(
        private_nh, params_, [this](const LimbSimParameters& next) { applyLiveParameters(next); });
  }

 private:
  ros::Duration republishPeriod() const {
    return ros::Duration(params_.publish_rate > 0.0 ? 1.0 / params_.publish_rate : 1.0);
  }

  // A set of live parameters (dynamic_reconfigure, limb_sim_reconfigure.hpp), at once: the republishing from its next
  // period (from now), the mocap noise from its next sample.
  void applyLiveParameters(const LimbSimParameters& next) {
    params_.publish_rate = next.publish_rate;
    params_.mocap.noise_std = next.mocap.noise_std;
    timer_.setPeriod(republishPeriod());
    if (params_.publish_rate > 0.0) {
      timer_.start();
    } else {
      timer_.stop();
    }
    if (mocap_sampler_) mocap_sampler_->setNoiseStd(params_.mocap.noise_std);
  }

  void onCommand(const kt_msgs::TendonForces::ConstPtr& msg) {
    Tensions T = toTensions(*msg);
    for (int i = 0; i < kTendonCount; ++i) {
      if (!std::isfinite(T(i)) || T(i) < 0.0) {
        ROS_ERROR(
            "limb_sim_node: rejected tendon command %s: tension of tendon %d must be finite and "
            "non-negative; the state is unchanged",
            describe(T).c_str(), i + 1);
        return;
      }
    }
    const double max = params_.model.max_tension;
    for (int i = 0; i < kTendonCount; ++i) {
      if (T(i) > max) {
        ROS_WARN("limb_sim_node: tension of tendon %d = %g N is above the maximum; clamped to %g N", i + 1, T(i), max);
        T(i) = max;
      }
    }

    RodSolution result;
    try {
      result = solver_->solve(T);
    } catch (const std::exception& e) {
      result = RodSolution{};
      result.status = SolveStatus::kNotConverged;
      result.message = std::string("solver threw: ") + e.what();
    }
    result.tensions = T;
    if (result.converged) {
      shape_ = std::move(result);
      attempt_ = shape_;
    } else {
      if (result.message.find(toString(result.status)) == std::string::npos) {
        result.message = std::string(toString(result.status)) + ": " + result.message;
      }
      ROS_ERROR("limb_sim_node: the solve for %s failed (%s); keeping the last good shape", describe(T).c_str(),
                result.message.c_str());
      attempt_ = std::move(result);
    }
    publishState();
    publishMarkers();
  }

  void onTimer(const ros::TimerEvent&) { publishState(); }

  // kt/mocap/tip and kt/tendon_states, what a motion-capture system and load cells on a real limb would publish
  // (kt_bringup/docs/real_limb.md). Each sample describes the current shape and is stamped when it is taken.
  void startSensorOutputs(ros::NodeHandle& nh) {
    const MocapOptions& mocap = params_.mocap;
    if (mocap.enabled) {
      mocap_frame_ = mocap.frame.empty() ? params_.world_frame : mocap.frame;
      const Eigen::Isometry3d frame_T_base =
          mocap_frame_ == params_.world_frame ? description_.world_T_base : Eigen::Isometry3d::Identity();
      mocap_sampler_.emplace(mocap, frame_T_base);
      mocap_delay_.emplace(static_cast<std::size_t>(mocap.delaySamples()));
      mocap_pub_ = nh.advertise<geometry_msgs::PoseStamped>("kt/mocap/tip", 100);
      mocap_timer_ = nh.createTimer(ros::Duration(1.0 / mocap.rate), &Impl::onMocapTimer, this);
      ROS_INFO(
          "limb_sim_node: mocap-like tip on %s at %.4g Hz in %s, noise %.4g m per axis, delay %.4g s (%d samples), "
          "marker at (%.4g, %.4g, %.4g) m in %s",
          mocap_pub_.getTopic().c_str(), mocap.rate, mocap_frame_.c_str(), mocap.noise_std,
          mocap.delaySamples() / mocap.rate, mocap.delaySamples(), mocap.marker_offset.x(), mocap.marker_offset.y(),
          mocap.marker_offset.z(), params_.tip_frame.c_str());
    }
    if (params_.tendon_states.enabled) {
      tendon_pub_ = nh.advertise<sensor_msgs::JointState>("kt/tendon_states", 100);
      tendon_timer_ = nh.createTimer(ros::Duration(1.0 / params_.tendon_states.rate), &Impl::onTendonTimer, this);
      ROS_INFO("limb_sim_node: tendon tensions on %s at %.4g Hz", tendon_pub_.getTopic().c_str(),
               params_.tendon_states.rate);
    }
  }

  void onMocapTimer(const ros::TimerEvent&) {
    geometry_msgs::PoseStamped marker;
    marker.header.stamp = ros::Time::now();
    marker.header.frame_id = mocap_frame_;
    marker.pose = toPose(mocap_sampler_->sample(tipTransform(shape_)));
    if (std::optional<geometry_msgs::PoseStamped> due = mocap_delay_->push(std::move(marker))) {
      mocap_pub_.publish(*due);
    }
  }

  // The tensions applied now (the last accepted command, as in kt/limb_state), stamped now.
  void onTendonTimer(const ros::TimerEvent&) {
    tendon_pub_.publish(toJointState(tendon_names_, attempt_.tensions, ros::Time::now()));
  }

  // State, tip pose and the tip's tf, all stamped now: they describe the limb as it currently is.
  void publishState() {
    std_msgs::Header header;
    header.stamp = ros::Time::now();
    header.frame_id = params_.base_frame;
    // A shared pointer: a subscriber in the same nodelet manager (the IK node) gets it without a copy.
    const kt_msgs::LimbState::Ptr state = boost::make_shared<kt_msgs::LimbState>(toLimbState(shape_, attempt_, header));
    state_pub_.publish(state);
    tip_pub_.publish(toTipPose(*state));
    broadcaster_.sendTransform(toTransform(toIsometry(state->tip_pose), header, params_.tip_frame));
    if (joint_state_pub_) joint_state_pub_.publish(toJointState(tendon_names_, attempt_.tensions, header.stamp));
  }

  // Markers only change with the shape; the topic is latched. Stamp zero: rviz uses the latest transform.
  void publishMarkers() {
    std_msgs::Header header;
    header.frame_id = params_.base_frame;
    marker_pub_.publish(makeRodMarkers(shape_, params_.model, attempt_.converged, header, marker_options_));
  }

  // Gravity is a parameter in limb_base; the mount says where "down" (-z of world) is. Disagreement is legal (e.g. a
  // deliberately horizontal limb in a test) but usually a mistake.
  void warnOnGravityMismatch() const {
    const Environment& env = params_.model.environment;
    if (!env.hasGravity()) return;
    const Eigen::Vector3d down = description_.world_T_base.linear().transpose() * -Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d g = env.gravityUnit();
    const double angle = std::acos(std::clamp(down.dot(g), -1.0, 1.0));
    if (angle > 1e-2) {
      ROS_WARN(
          "limb_sim_node: environment/gravity_direction (%.3f, %.3f, %.3f) in %s is %.1f deg away from -z of %s "
          "under the URDF mount, which is (%.3f, %.3f, %.3f)",
          g.x(), g.y(), g.z(), params_.base_frame.c_str(), angle * 180.0 / M_PI, params_.world_frame.c_str(), down.x(),
          down.y(), down.z());
    }
  }

  LimbSimParameters params_;
  LimbDescription description_;
  RodMarkerOptions marker_options_;
  std::unique_ptr<ForwardSolver> solver_;
  RodSolution shape_;    // the last good (converged) shape
  RodSolution attempt_;  // the solve of the last accepted command: tensions, converged, iterations, residual, message
  std::vector<TendonJoint> tendon_joints_;  // the URDF's, in tendon order; empty without tendon joints
  std::array<std::string, kTendonCount> tendon_names_;

  ros::Publisher state_pub_, tip_pub_, marker_pub_, joint_state_pub_;
  ros::Subscriber command_sub_;
  ros::Timer timer_;

  std::string mocap_frame_;
  std::optional<MocapSampler> mocap_sampler_;
  std::optional<DelayLine<geometry_msgs::PoseStamped>> mocap_delay_;
  ros::Publisher mocap_pub_, tendon_pub_;
  ros::Timer mocap_timer_, tendon_timer_;
  tf2_ros::TransformBroadcaster broadcaster_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
  std::unique_ptr<LimbSimReconfigure> reconfigure_;  // the live parameters' server
};

namespace {

LimbDescription loadDescription(ros::NodeHandle& nh, const LimbSimParameters& params) {
  std::string urdf_xml;
  if (!nh.getParam("robot_description", urdf_xml)) {
    throw DescriptionError("parameter " + nh.resolveName("robot_description") +
                           " is not set (or not a string); load the limb's URDF, e.g. kt_cosserat_sim/urdf/limb.urdf");
  }
  LimbDescription description = parseLimbDescription(urdf_xml, params.world_frame, params.base_frame, params.tip_frame);
  checkNominalShape(description, params.model.geometry.length);
  return description;
}

}  // namespace

LimbSimNode::LimbSimNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  const LimbSimParameters params = loadFromROS(private_nh);
  impl_ = std::make_unique<Impl>(nh, private_nh, params, loadDescription(nh, params));
}

LimbSimNode::~LimbSimNode() = default;

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
