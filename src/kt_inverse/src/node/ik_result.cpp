#include "ik_result.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace kt_inverse {
namespace inverse_node {
namespace {

geometry_msgs::Point point(const Eigen::Vector3d& p) {
  geometry_msgs::Point msg;
  msg.x = p.x();
  msg.y = p.y();
  msg.z = p.z();
  return msg;
}

}  // namespace

kt_msgs::IkResult makeIkResult(const WaypointOutcome& o, double tolerance, const std::string& frame) {
  kt_msgs::IkResult msg;
  msg.header.stamp.fromNSec(static_cast<uint64_t>(o.waypoint.stamp_ns));
  msg.header.frame_id = frame;
  msg.goal = point(o.waypoint.target);
  msg.refined = o.model.has_value();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  msg.reachable = o.model && o.model->reachable;
  msg.model_tip = point(o.model ? o.model->model_tip : Eigen::Vector3d::Constant(nan));
  msg.nearest_distance = o.model ? o.model->nearest_distance : nan;
  msg.measured_tip = point(o.measured_tip);
  msg.error = (o.measured_tip - o.waypoint.target).norm();
  for (int i = 0; i < 4; ++i) msg.tension[i] = o.tension(i);
  msg.steps = o.steps;
  msg.maneuvers = o.model ? o.model->maneuvers : 0;
  msg.maneuver = msg.maneuvers > 0;
  std::ostringstream why;
  why.precision(4);
  if (o.failure) {
    msg.status = kt_msgs::IkResult::FAILED;
    why << "the model step failed: " << *o.failure;
  } else if (o.preempted) {
    msg.status = kt_msgs::IkResult::PREEMPTED;
    why << *o.preempted << " after " << o.steps << " command(s); the measured tip is " << 1e3 * msg.error
        << " mm from the goal";
  } else if (msg.error <= tolerance) {
    msg.status = kt_msgs::IkResult::REACHED;
  } else if (o.model && !o.model->reachable) {
    msg.status = kt_msgs::IkResult::UNREACHABLE;
    why << "unreachable on the IK model: the nearest reachable tip is " << 1e3 * o.model->nearest_distance
        << " mm away; the measured tip is " << 1e3 * msg.error << " mm from the goal";
  } else {
    msg.status = kt_msgs::IkResult::NOT_REACHED;
    why << "not reached: the measured tip is " << 1e3 * msg.error << " mm from the goal after " << o.steps
        << " command(s) (tolerance " << 1e3 * tolerance << " mm)";
  }
  msg.message = why.str();
  return msg;
}

kt_msgs::IkResult makeRejectedResult(const std::string& why, std::int64_t stamp_ns, const std::string& frame) {
  kt_msgs::IkResult msg;
  msg.header.stamp.fromNSec(static_cast<uint64_t>(stamp_ns));
  msg.header.frame_id = frame;
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  msg.goal = msg.model_tip = msg.measured_tip = point(nan);
  msg.nearest_distance = msg.error = nan.x();
  msg.status = kt_msgs::IkResult::REJECTED;
  msg.message = why;
  return msg;
}

}  // namespace inverse_node
}  // namespace kt_inverse
