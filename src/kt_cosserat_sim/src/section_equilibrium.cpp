#include "kt_cosserat_sim/section_equilibrium.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <cmath>

namespace kt_cosserat_sim {
namespace {

constexpr int kMaxNewtonIterations = 60;
constexpr double kCurvatureStepTolerance = 1e-7;  // rad/m
constexpr double kStretchStepTolerance = 1e-9;

// Residual of the cut equilibrium (moment rows 0-2, axial force row 3) and its Jacobian with respect to
// (kappa, stretch). With t_i = q_i/|q_i| and dt_i/dq_i = (I - t_i t_i^T)/|q_i|, the moment block is
// K + (1 + epsilon_3) sum_i T_i [r_i]x^T (dt_i/dq_i) [r_i]x, written with c_i = t_i x r_i as
// K + (1 + epsilon_3) sum_i T_i (|r_i|^2 I - r_i r_i^T - c_i c_i^T) / |q_i|: symmetric positive definite.
void evaluate(const CrossSection& section, const Tensions& tensions, const SectionLoad& load, AxialLaw law,
              const SectionStrain& strain, Eigen::Vector4d& g, Eigen::Matrix4d& J) {
  const bool extensible = law == AxialLaw::kExtensible;
  const double lambda = strain.stretch;
  Eigen::Vector3d g_m = section.K.cwiseProduct(strain.kappa) - load.moment;
  double g_n = section.EA * (lambda - 1.0) - load.force.z();
  Eigen::Matrix3d J_mm = section.K.asDiagonal();
  Eigen::Vector3d J_ms = Eigen::Vector3d::Zero();
  Eigen::Vector3d J_nm = Eigen::Vector3d::Zero();
  double J_ns = section.EA;
  for (int i = 0; i < kTendonCount; ++i) {
    const double T = tensions(i);
    if (T == 0.0) continue;
    const Eigen::Vector3d& r = section.r[i];
    const Eigen::Vector3d d = Eigen::Vector3d::UnitZ() + strain.kappa.cross(r);  // dq_i / d stretch
    const Eigen::Vector3d q = lambda * d + section.dr_ds[i];
    const double inv_norm = 1.0 / q.norm();
    const Eigen::Vector3d t = q * inv_norm;
    const Eigen::Vector3d c = t.cross(r);
    g_m -= T * c;
    const double w = T * lambda * inv_norm;
    J_mm.noalias() += w * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose() - c * c.transpose());
    if (extensible) {
      g_n += T * t.z();
      const Eigen::Vector3d Pd = inv_norm * (d - t * t.dot(d));                     // dt_i / d stretch
      const Eigen::Vector3d p = inv_norm * (Eigen::Vector3d::UnitZ() - t * t.z());  // (dt_i/dq_i)^T e3
      J_ms += T * r.cross(Pd);
      J_nm -= T * lambda * p.cross(r);
      J_ns += T * Pd.z();
    }
  }
  g.head<3>() = g_m;
  J.topLeftCorner<3, 3>() = J_mm;
  if (extensible) {
    g(3) = g_n;
    J.block<3, 1>(0, 3) = J_ms;
    J.block<1, 3>(3, 0) = J_nm.transpose();
    J(3, 3) = J_ns;
  } else {
    g(3) = 0.0;
    J.block<3, 1>(0, 3).setZero();
    J.block<1, 3>(3, 0).setZero();
    J(3, 3) = 1.0;
  }
}

Eigen::Vector4d newtonStep(const Eigen::Vector4d& g, const Eigen::Matrix4d& J, AxialLaw law) {
  if (law == AxialLaw::kExtensible) return -J.partialPivLu().solve(g);
  Eigen::Vector4d step = Eigen::Vector4d::Zero();
  // Symmetric positive definite 3x3: the closed-form inverse is the cheapest accurate solve.
  const Eigen::Matrix3d J_mm = J.topLeftCorner<3, 3>();
  step.head<3>() = -(J_mm.inverse() * g.head<3>());
  return step;
}

}  // namespace

std::array<Eigen::Vector3d, kTendonCount> tendonTangents(const CrossSection& section, const SectionStrain& strain) {
  std::array<Eigen::Vector3d, kTendonCount> tangents;
  for (int i = 0; i < kTendonCount; ++i) {
    tangents[i] = (strain.stretch * (Eigen::Vector3d::UnitZ() + strain.kappa.cross(section.r[i])) + section.dr_ds[i])
                      .normalized();
  }
  return tangents;
}

SectionSolveResult solveSectionStrain(const CrossSection& section, const Tensions& tensions, const SectionLoad& load,
                                      AxialLaw law, double min_stretch, SectionStrain& strain, double& residual) {
  if (law == AxialLaw::kInextensible) strain.stretch = 1.0;
  // The stretch iterate is kept inside the admissible range; the law's range is checked on the converged value.
  const double stretch_floor = 0.5 * min_stretch;
  Eigen::Vector4d g;
  Eigen::Matrix4d J;
  evaluate(section, tensions, load, law, strain, g, J);
  for (int iteration = 0; iteration < kMaxNewtonIterations; ++iteration) {
    const Eigen::Vector4d step = newtonStep(g, J, law);
    if (step.head<3>().norm() < kCurvatureStepTolerance && std::abs(step(3)) < kStretchStepTolerance) {
      // Newton converges quadratically here: after so small a step the error is far below round-off of the
      // strains, so the step is taken without another evaluation and |g| before it bounds the residual.
      strain.kappa += step.head<3>();
      strain.stretch += step(3);
      residual = g.head<3>().norm();
      if (law == AxialLaw::kExtensible && strain.stretch < min_stretch) return SectionSolveResult::kStretchOutOfRange;
      return SectionSolveResult::kConverged;
    }
    // The tendon terms are bounded and the moment Jacobian is positive definite, so the full step is a descent
    // direction; halve it while it does not reduce the residual.
    const double g_norm = g.norm();
    SectionStrain trial;
    Eigen::Vector4d g_trial;
    Eigen::Matrix4d J_trial;
    double scale = 1.0;
    for (int halving = 0; halving < 30; ++halving, scale *= 0.5) {
      trial.kappa = strain.kappa + scale * step.head<3>();
      trial.stretch = std::max(stretch_floor, strain.stretch + scale * step(3));
      evaluate(section, tensions, load, law, trial, g_trial, J_trial);
      if (g_trial.norm() <= g_norm || !std::isfinite(g_norm)) break;
    }
    strain = trial;
    g = g_trial;
    J = J_trial;
  }
  residual = g.head<3>().norm();
  if (law == AxialLaw::kExtensible && strain.stretch <= stretch_floor) {
    // Report the stretch the linear law asks for at this iterate, 1 + n_3 / (E A), not the clamped iterate.
    strain.stretch -= g(3) / section.EA;
    return SectionSolveResult::kStretchOutOfRange;
  }
  return SectionSolveResult::kNotConverged;
}

}  // namespace kt_cosserat_sim
