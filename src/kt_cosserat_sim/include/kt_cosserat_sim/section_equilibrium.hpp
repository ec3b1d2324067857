// Equilibrium of the cut at one cross-section: the strains (kappa, epsilon_3) that balance the load carried by the
// distal part of the limb. This is stage one of the two-stage scheme (Renda et al. 2012).
//
// Cutting the limb at s and taking the distal part [s, L] together with its pieces of tendon as the free body, the
// tendon loads of Rucker & Webster 2011 (distributed f_i = T_i d/ds(t_i) plus the point force -T_i t_i(L) at the
// termination) integrate to the tension of each tendon acting at its cut along the local tangent t_i(s):
//   n(s) = F_g(s) - sum_i T_i t_i(s)                      (eq. 2 integrated over [s, L])
//   m(s) = M_g(s) - sum_i T_i (R r_i(s)) x t_i(s)          (eq. 3 integrated over [s, L])
// with F_g, M_g the force and the moment about p(s) of the distributed net weight of [s, L]. In the section frame,
// with eq. 4 (m = R diag(EI, EI, GJ) kappa) and eq. 5 (E A epsilon_3 = n_3):
//   K kappa + sum_i T_i r_i x q_i/|q_i| = R^T M_g,      E A epsilon_3 = e3 . (R^T F_g - sum_i T_i q_i/|q_i|)
// where q_i = R^T p_i' = (1 + epsilon_3)(e3 + kappa x r_i) + dr_i/ds is the tendon tangent (eq. 1 applied to
// p_i = p + R r_i).
// With tendon friction (tendon_friction.hpp) the same free body holds: the friction between a tendon and its sheath
// is internal to it, so the cut carries the local tension T_i(s), and these equations hold with T_i = T_i(s)
// (the point load at the disc with T_i(L)); `tensions` is then the tension profile's value at this section.
#pragma once

#include "kt_cosserat_sim/limb_parameters.hpp"
#include "kt_cosserat_sim/tapered_rod.hpp"

#include <Eigen/Core>

#include <array>

namespace kt_cosserat_sim {

struct SectionStrain {
  Eigen::Vector3d kappa = Eigen::Vector3d::Zero();  // curvature in the section frame
  double stretch = 1.0;                             // 1 + epsilon_3
};

struct SectionLoad {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // R^T F_g: external load of the distal part, section frame
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // R^T M_g, about p(s)
};

enum class SectionSolveResult { kConverged, kNotConverged, kStretchOutOfRange };

// Unit tendon tangents t_i in the section frame for the given strain.
std::array<Eigen::Vector3d, kTendonCount> tendonTangents(const CrossSection& section, const SectionStrain& strain);

// Newton's method on the cut equilibrium, starting from `strain` (the warm start) and overwriting it.
// `residual` receives the final moment imbalance (N m). On kStretchOutOfRange, strain.stretch is the stretch
// 1 + n_3 / (E A) that the linear law would require.
SectionSolveResult solveSectionStrain(const CrossSection& section, const Tensions& tensions, const SectionLoad& load,
                                      AxialLaw law, double min_stretch, SectionStrain& strain, double& residual);

}  // namespace kt_cosserat_sim
