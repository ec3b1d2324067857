#include "kt_cosserat_sim/tapered_rod.hpp"

#include <cmath>

namespace kt_cosserat_sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

TaperedRod::TaperedRod(const LimbModel& model) : model_(model), gravity_direction_(Eigen::Vector3d::Zero()) {
  if (model_.environment.hasGravity()) {
    gravity_direction_ = model_.environment.gravityUnit();
  }
}

double TaperedRod::radiusAt(double s) const {
  const LimbGeometry& g = model_.geometry;
  return 0.5 * (g.base_diameter + (g.tip_diameter - g.base_diameter) * s / g.length);
}

double TaperedRod::netWeightDensity() const {
  const Environment& env = model_.environment;
  return (model_.material.density - env.fluid_density) * env.gravity;
}

CrossSection TaperedRod::section(double s) const {
  const LimbGeometry& g = model_.geometry;
  const LimbMaterial& mat = model_.material;
  CrossSection c;
  c.s = s;
  c.radius = radiusAt(s);
  const double dr_ds = 0.5 * (g.tip_diameter - g.base_diameter) / g.length;
  const double r2 = c.radius * c.radius;
  const double r4 = r2 * r2;
  c.area = kPi * r2;
  c.EA = mat.youngs_modulus * c.area;
  const double EI = mat.youngs_modulus * kPi * r4 / 4.0;
  const double GJ = mat.shearModulus() * kPi * r4 / 2.0;
  c.K = Eigen::Vector3d(EI, EI, GJ);
  // d(r^4)/ds = 4 r^3 dr/ds
  c.dK_ds = c.K * (4.0 * dr_ds / c.radius);
  c.weight = netWeightDensity() * c.area;

  const double offset_slope = (g.tendon_offset_tip - g.tendon_offset_base) / g.length;
  const double offset = g.tendon_offset_base + offset_slope * s;
  for (int i = 0; i < kTendonCount; ++i) {
    const Eigen::Vector3d direction(std::cos(g.tendon_angle[i]), std::sin(g.tendon_angle[i]), 0.0);
    c.r[i] = offset * direction;
    c.dr_ds[i] = offset_slope * direction;
  }
  return c;
}

double TaperedRod::weightBeyond(double s) const {
  const LimbGeometry& g = model_.geometry;
  const double r0 = 0.5 * g.base_diameter;
  const double r1 = 0.5 * g.tip_diameter;
  const double rs = radiusAt(s);
  // int_s^L pi r(sigma)^2 dsigma with r linear in sigma
  double volume = 0.0;
  if (std::abs(r1 - r0) < 1e-15) {
    volume = kPi * r0 * r0 * (g.length - s);
  } else {
    volume = kPi * g.length * (r1 * r1 * r1 - rs * rs * rs) / (3.0 * (r1 - r0));
  }
  return netWeightDensity() * volume;
}

}  // namespace kt_cosserat_sim
