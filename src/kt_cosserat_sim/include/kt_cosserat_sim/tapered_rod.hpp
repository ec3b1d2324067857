// Cross-section properties of the linearly tapered limb at a material arc length s (paper, section III-B).
#pragma once

#include "kt_cosserat_sim/limb_parameters.hpp"

#include <Eigen/Core>

#include <array>

namespace kt_cosserat_sim {

struct CrossSection {
  double s = 0.0;       // material arc length
  double radius = 0.0;  // outer radius of the circular section
  double area = 0.0;    // A = pi r^2
  double EA = 0.0;      // axial stiffness (extensible law)
  Eigen::Vector3d K =
      Eigen::Vector3d::Zero();  // diagonal of diag(E I, E I, G J), I = pi r^4 / 4, J = pi r^4 / 2 (eq. 4)
  Eigen::Vector3d dK_ds = Eigen::Vector3d::Zero();  // its derivative along s
  double weight = 0.0;  // net weight per unit length, (rho - rho_fluid) g A, newtons per metre
  // r_i: tendon offsets in the section frame (d1, d2, d3) and their derivatives dr_i/ds due to the taper.
  std::array<Eigen::Vector3d, kTendonCount> r{};
  std::array<Eigen::Vector3d, kTendonCount> dr_ds{};
};

class TaperedRod {
 public:
  explicit TaperedRod(const LimbModel& model);

  CrossSection section(double s) const;
  // Integral of the net weight per length from s to the tip, W(s) = int_s^L (rho - rho_fluid) g A dsigma (exact).
  double weightBeyond(double s) const;
  double length() const { return model_.geometry.length; }
  const LimbModel& model() const { return model_; }
  // Unit gravity direction in limb_base (zero vector when gravity is off).
  const Eigen::Vector3d& gravityDirection() const { return gravity_direction_; }

 private:
  double radiusAt(double s) const;
  double netWeightDensity() const;  // (rho - rho_fluid) g

  LimbModel model_;
  Eigen::Vector3d gravity_direction_;
};

}  // namespace kt_cosserat_sim
