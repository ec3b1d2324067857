// Cut equilibrium of the solved shape, checked from the reported backbone alone: at every node the internal force
// and moment balance the net weight of the distal part (integrated here from the reported positions) and the
// tendon tensions acting along the tendon tangents at the cut; with the extensible law, E A epsilon_3 = n_3. With
// tendon friction the tension at the cut is the local T_i(s), which follows the capstan law along the tendon path.
#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/tapered_rod.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>

using namespace kt_cosserat_sim;

namespace {

struct CutLoad {
  Eigen::Vector3d force;
  Eigen::Vector3d moment;
};

// Distal weight and its moment about p(s_k), by composite Simpson rules on the reported (uniform) nodes: the 3/8
// rule over the first three intervals when the count beyond s_k is odd, the 1/3 rule over the rest.
std::vector<CutLoad> distalWeight(const TaperedRod& rod, const RodSolution& solution) {
  const std::size_t nodes = solution.nodeCount();
  const double h = solution.s[1] - solution.s[0];
  const Eigen::Vector3d g = rod.gravityDirection();
  std::vector<CutLoad> loads(nodes, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  for (std::size_t k = 0; k + 1 < nodes; ++k) {
    auto add = [&](std::size_t e, double weight) {
      const Eigen::Vector3d f = weight * h * rod.section(solution.s[e]).weight * g;
      loads[k].force += f;
      loads[k].moment += (solution.p[e] - solution.p[k]).cross(f);
    };
    std::size_t j = k;
    const std::size_t intervals = nodes - 1 - k;
    if (intervals == 1) {  // the quadratic through the last three nodes, over the last interval
      add(j - 1, -1.0 / 12.0);
      add(j, 8.0 / 12.0);
      add(j + 1, 5.0 / 12.0);
      continue;
    }
    if (intervals % 2 == 1) {
      for (std::size_t e = 0; e < 4; ++e) add(j + e, (e == 0 || e == 3 ? 3.0 : 9.0) / 8.0);
      j += 3;
    }
    for (; j + 2 < nodes; j += 2) {
      add(j, 1.0 / 3.0);
      add(j + 1, 4.0 / 3.0);
      add(j + 2, 1.0 / 3.0);
    }
  }
  return loads;
}

void expectCutEquilibrium(const LimbModel& model, const Tensions& T, double force_tolerance, double moment_tolerance) {
  SolverOptions options;
  options.nodes = 161;  // fine enough for the Simpson weight integrals above
  auto solver = makeForwardSolver(model, options);
  const RodSolution solution = solver->solve(T);
  ASSERT_TRUE(solution.converged) << solution.message;
  const TaperedRod rod(model);
  const std::vector<CutLoad> weight = distalWeight(rod, solution);
  const double mu = model.tendon_friction;
  Tensions theta = Tensions::Zero();  // the angle each tendon path has wrapped from the base, summed node to node
  std::array<Eigen::Vector3d, kTendonCount> previous_tangent;
  for (std::size_t k = 0; k < solution.nodeCount(); ++k) {
    const CrossSection c = rod.section(solution.s[k]);
    const Eigen::Matrix3d& R = solution.R[k];
    const Eigen::Vector3d& kappa = solution.u[k];
    const double stretch = solution.stretch[k];
    Eigen::Vector3d force = -weight[k].force;
    Eigen::Vector3d moment = -weight[k].moment;
    for (int i = 0; i < kTendonCount; ++i) {
      // p_i' = R ((1 + epsilon_3)(e3 + kappa x r_i) + r_i')
      const Eigen::Vector3d t =
          (R * (stretch * (Eigen::Vector3d::UnitZ() + kappa.cross(c.r[i])) + c.dr_ds[i])).normalized();
      const double tension = solution.tendon_tension[k](i);
      force += tension * t;
      moment += tension * (R * c.r[i]).cross(t);
      if (k > 0) theta(i) += std::atan2(previous_tangent[i].cross(t).norm(), previous_tangent[i].dot(t));
      previous_tangent[i] = t;
      // T_i(s) = T_i(0) exp(-mu theta_i(s)): every tendon of a solve from rest is pulled. theta here is summed over
      // the reported nodes only (the solver also uses the midpoints): second order in h.
      EXPECT_NEAR(tension, T(i) * std::exp(-mu * theta(i)), 1e-5 * T(i)) << "node " << k << ", tendon " << i + 1;
    }
    // Rod material's internal force and moment plus the tendons' pull balance the distal weight.
    force += solution.n[k];
    moment += R * c.K.cwiseProduct(kappa);
    EXPECT_LT(force.norm(), force_tolerance) << "node " << k;
    EXPECT_LT(moment.norm(), moment_tolerance) << "node " << k;
    EXPECT_LT((solution.m[k] - R * c.K.cwiseProduct(kappa)).norm(), 1e-15);
    if (model.axial_law == AxialLaw::kExtensible) {
      EXPECT_NEAR(c.EA * (stretch - 1.0), (R.transpose() * solution.n[k]).z(), 1e-7) << "node " << k;
    }
  }
}

}  // namespace

TEST(CutEquilibrium, HoldsAtEveryNodeWithoutGravity) {
  LimbModel model;
  model.environment.gravity = 0.0;
  for (const Tensions& T : {Tensions(1, 0, 0, 0), Tensions(3, 9, 1, 4), Tensions(10, 0, 0, 10)}) {
    expectCutEquilibrium(model, T, 1e-12, 1e-12);
  }
}

TEST(CutEquilibrium, HoldsAtEveryNodeWithGravity) {
  for (const Tensions& T : {Tensions(5, 0, 0, 0), Tensions(3, 9, 1, 4), Tensions(0, 2, 10, 7)}) {
    expectCutEquilibrium(LimbModel{}, T, 1e-8, 1e-8);
  }
}

TEST(CutEquilibrium, HoldsWithTendonFrictionAndItsTensionFollowsTheCapstanLaw) {
  for (const double gravity : {0.0, 9.81}) {
    LimbModel model;
    model.environment.gravity = gravity;
    model.tendon_friction = 0.3;
    for (const Tensions& T : {Tensions(5, 0, 0, 0), Tensions(3, 9, 1, 4), Tensions(0, 2, 10, 7)}) {
      expectCutEquilibrium(model, T, 1e-8, 1e-8);
    }
  }
}

TEST(CutEquilibrium, HoldsWithTheExtensibleLaw) {
  LimbModel model;
  model.axial_law = AxialLaw::kExtensible;
  for (const Tensions& T : {Tensions(1, 0, 0, 0), Tensions(2, 1, 0, 0.5)}) expectCutEquilibrium(model, T, 1e-6, 1e-6);
}
