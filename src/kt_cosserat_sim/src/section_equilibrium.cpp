#include "kt_cosserat_sim/section_equilibrium.hpp"

#include "kt_cosserat_sim/lie_group.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace kt_cosserat_sim {
namespace {

constexpr int kMaxNewtonIterations = 60;
constexpr double kCurvatureStepTolerance = 1e-12;  // rad/m
constexpr double kStretchStepTolerance = 1e-14;

struct TendonTerms {
  Eigen::Vector3d q;        // q_i, tendon tangent (not normalised)
  Eigen::Vector3d t;        // q_i / |q_i|
  Eigen::Matrix3d dt_dq;    // (I - t t^T) / |q_i|
};

TendonTerms tendonTerms(const CrossSection& section, int i, const SectionStrain& strain) {
  TendonTerms terms;
  terms.q = strain.stretch * (Eigen::Vector3d::UnitZ() + strain.kappa.cross(section.r[i])) + section.dr_ds[i];
  const double norm = terms.q.norm();
  terms.t = terms.q / norm;
  terms.dt_dq = (Eigen::Matrix3d::Identity() - terms.t * terms.t.transpose()) / norm;
  return terms;
}

// Residual of the cut equilibrium (moment rows 0-2, axial force row 3) and its Jacobian with respect to
// (kappa, stretch).
void evaluate(const CrossSection& section, const Tensions& tensions, const SectionLoad& load, AxialLaw law,
              const SectionStrain& strain, Eigen::Vector4d& g, Eigen::Matrix4d& J) {
  g.head<3>() = section.K.cwiseProduct(strain.kappa) - load.moment;
  g(3) = section.EA * (strain.stretch - 1.0) - load.force.z();
  J.setZero();
  J.topLeftCorner<3, 3>() = section.K.asDiagonal();
  J(3, 3) = section.EA;
  for (int i = 0; i < kTendonCount; ++i) {
    const double T = tensions(i);
    if (T == 0.0) continue;
    const TendonTerms terms = tendonTerms(section, i, strain);
    const Eigen::Matrix3d r_hat = skew(section.r[i]);
    g.head<3>() += T * section.r[i].cross(terms.t);
    g(3) += T * terms.t.z();
    const Eigen::Matrix3d dt_dkappa = terms.dt_dq * (-strain.stretch * r_hat);
    const Eigen::Vector3d dt_dstretch = terms.dt_dq * (Eigen::Vector3d::UnitZ() + strain.kappa.cross(section.r[i]));
    J.topLeftCorner<3, 3>() += T * r_hat * dt_dkappa;
    J.block<3, 1>(0, 3) += T * r_hat * dt_dstretch;
    J.block<1, 3>(3, 0) += T * dt_dkappa.row(2);
    J(3, 3) += T * dt_dstretch.z();
  }
  if (law == AxialLaw::kInextensible) {
    g(3) = 0.0;
    J.row(3).setZero();
    J.col(3).setZero();
    J(3, 3) = 1.0;
  }
}

}  // namespace

std::array<Eigen::Vector3d, kTendonCount> tendonTangents(const CrossSection& section, const SectionStrain& strain) {
  std::array<Eigen::Vector3d, kTendonCount> tangents;
  for (int i = 0; i < kTendonCount; ++i) tangents[i] = tendonTerms(section, i, strain).t;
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
    const Eigen::Vector4d step = -J.partialPivLu().solve(g);
    // The tendon terms are bounded and their Jacobian is positive semi-definite, so the full step is a descent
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
    if ((scale * step.head<3>()).norm() < kCurvatureStepTolerance &&
        std::abs(scale * step(3)) < kStretchStepTolerance) {
      residual = g.head<3>().norm();
      if (law == AxialLaw::kExtensible && strain.stretch < min_stretch) return SectionSolveResult::kStretchOutOfRange;
      return SectionSolveResult::kConverged;
    }
  }
  residual = g.head<3>().norm();
  if (law == AxialLaw::kExtensible && strain.stretch <= stretch_floor) return SectionSolveResult::kStretchOutOfRange;
  return SectionSolveResult::kNotConverged;
}

}  // namespace kt_cosserat_sim
