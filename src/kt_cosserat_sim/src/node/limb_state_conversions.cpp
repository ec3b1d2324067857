#include "limb_state_conversions.hpp"

namespace kt_cosserat_sim {
namespace limb_sim {

Eigen::Matrix3d messageFrame(const Eigen::Matrix3d& R) {
  Eigen::Matrix3d frame;
  frame.col(0) = R.col(2);
  frame.col(1) = R.col(0);
  frame.col(2) = R.col(1);
  return frame;
}

geometry_msgs::Pose toPose(const Eigen::Isometry3d& T) {
  Eigen::Quaterniond q(T.linear());
  q.normalize();
  if (q.w() < 0.0) q.coeffs() *= -1.0;  // one representative of +-q, for reproducible messages
  geometry_msgs::Pose pose;
  pose.position.x = T.translation().x();
  pose.position.y = T.translation().y();
  pose.position.z = T.translation().z();
  pose.orientation.x = q.x();
  pose.orientation.y = q.y();
  pose.orientation.z = q.z();
  pose.orientation.w = q.w();
  return pose;
}

Eigen::Isometry3d toIsometry(const geometry_msgs::Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  T.linear() = Eigen::Quaterniond(pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z)
                   .normalized()
                   .toRotationMatrix();
  return T;
}

Eigen::Isometry3d tipTransform(const RodSolution& shape) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = shape.tipPosition();
  T.linear() = messageFrame(shape.tipOrientation());
  return T;
}

Tensions toTensions(const kt_msgs::TendonForces& msg) {
  Tensions T;
  for (int i = 0; i < kTendonCount; ++i) T(i) = msg.tension[i];
  return T;
}

kt_msgs::LimbState toLimbState(const RodSolution& shape, const RodSolution& attempt, const std_msgs::Header& header) {
  kt_msgs::LimbState state;
  state.header = header;
  for (int i = 0; i < kTendonCount; ++i) state.tension[i] = attempt.tensions(i);
  if (!shape.p.empty()) state.tip_pose = toPose(tipTransform(shape));
  state.backbone.resize(shape.p.size());
  for (std::size_t k = 0; k < shape.p.size(); ++k) {
    state.backbone[k].x = shape.p[k].x();
    state.backbone[k].y = shape.p[k].y();
    state.backbone[k].z = shape.p[k].z();
  }
  state.converged = attempt.converged;
  state.iterations = attempt.iterations;
  state.residual = attempt.residual;
  state.message = attempt.message;
  return state;
}

geometry_msgs::PoseStamped toTipPose(const kt_msgs::LimbState& state) {
  geometry_msgs::PoseStamped pose;
  pose.header = state.header;
  pose.pose = state.tip_pose;
  return pose;
}

geometry_msgs::TransformStamped toTransform(const Eigen::Isometry3d& parent_T_child, const std_msgs::Header& header,
                                            const std::string& child_frame) {
  const geometry_msgs::Pose pose = toPose(parent_T_child);
  geometry_msgs::TransformStamped transform;
  transform.header = header;
  transform.child_frame_id = child_frame;
  transform.transform.translation.x = pose.position.x;
  transform.transform.translation.y = pose.position.y;
  transform.transform.translation.z = pose.position.z;
  transform.transform.rotation = pose.orientation;
  return transform;
}

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
