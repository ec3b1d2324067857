#include "kt_cosserat_sim/lie_group.hpp"

#include <cmath>

namespace kt_cosserat_sim {

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

RigidTransform expTwist(const Eigen::Vector3d& v, const Eigen::Vector3d& w) {
  const double theta2 = w.squaredNorm();
  const double theta = std::sqrt(theta2);
  // Coefficients of Rodrigues' formula and of the SE(3) left Jacobian V; Taylor series near theta = 0 where the
  // closed forms lose precision.
  double a, b, c;
  if (theta < 1e-4) {
    a = 1.0 - theta2 / 6.0 + theta2 * theta2 / 120.0;
    b = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
    c = 1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0;
  } else {
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
    c = (theta - std::sin(theta)) / (theta2 * theta);
  }
  const Eigen::Matrix3d W = skew(w);
  const Eigen::Matrix3d W2 = W * W;
  RigidTransform g;
  g.R = Eigen::Matrix3d::Identity() + a * W + b * W2;
  g.p = (Eigen::Matrix3d::Identity() + b * W + c * W2) * v;
  return g;
}

}  // namespace kt_cosserat_sim
