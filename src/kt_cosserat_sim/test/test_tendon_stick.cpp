// The stick rule of Coulomb capstan friction (tendon_friction.hpp): after a reversal only the part of a tendon near
// the base slides; a released tendon pays out and its tension never rises, a pulled one the reverse; the shape is
// continuous in the command at a reversal; the friction state (with its profile) decides the shape.
#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/tapered_rod.hpp"
#include "kt_cosserat_sim/tendon_friction.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

using namespace kt_cosserat_sim;

namespace {

LimbModel withFriction(double mu) {
  LimbModel model;
  model.tendon_friction = mu;
  return model;
}

// Length of tendon i's path inside the limb, Simpson's rule over the nodes of |p_i'| = |(1 + epsilon_3) (e3 + kappa x
// r_i) + r_i'| (RodSolution::u is kappa).
double pathLength(const TaperedRod& rod, const RodSolution& solution, int i) {
  const std::size_t n = solution.nodeCount();
  const double h = solution.s[1] - solution.s[0];
  double length = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const CrossSection c = rod.section(solution.s[k]);
    const double weight = (k == 0 || k == n - 1) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    length += weight * h / 3.0 *
              (solution.stretch[k] * (Eigen::Vector3d::UnitZ() + solution.u[k].cross(c.r[i])) + c.dr_ds[i]).norm();
  }
  return length;
}

}  // namespace

TEST(StickSlipTension, SlidesOnlyWhereTheLawCrossesThePreviousTension) {
  EXPECT_EQ(stickSlipTension(2.0, TendonSliding::kReleased, 3.0), 2.0);
  EXPECT_EQ(stickSlipTension(4.0, TendonSliding::kReleased, 3.0), 3.0);
  EXPECT_EQ(stickSlipTension(2.0, TendonSliding::kPulled, 3.0), 3.0);
  EXPECT_EQ(stickSlipTension(4.0, TendonSliding::kPulled, 3.0), 4.0);
}

// Coulomb friction with an inextensible tendon: a tendon that is released pays out (its path in the limb gets no
// shorter) and its tension falls or stays everywhere; one that is pulled is drawn in and its tension rises or stays.
// The full-sliding rule broke both on the first release (at mu 0.1 the tendon was drawn in by 14.7 mm).
TEST(FrictionStick, AReleasedTendonPaysOutAndItsTensionNeverRises) {
  for (const double mu : {0.1, 0.2, 0.3}) {
    const LimbModel model = withFriction(mu);
    const TaperedRod rod(model);
    auto solver = makeForwardSolver(model, SolverOptions{});
    RodSolution previous = solver->solve(Tensions::Zero());
    for (int k = 1; k <= 40; ++k) {
      const double T1 = 0.25 * (k <= 20 ? k : 40 - k);
      const RodSolution solution = solver->solve(Tensions(T1, 0, 0, 0));
      ASSERT_TRUE(solution.converged) << "mu " << mu << ", T1 " << T1 << ": " << solution.message;
      const bool releasing = k > 20;
      const double drawn_in = pathLength(rod, previous, 0) - pathLength(rod, solution, 0);
      if (releasing) {
        EXPECT_LE(drawn_in, 1e-9) << "mu " << mu << ", T1 " << T1;
      } else {
        EXPECT_GE(drawn_in, -1e-9) << "mu " << mu << ", T1 " << T1;
      }
      for (std::size_t j = 0; j < solution.nodeCount(); ++j) {
        const double change = solution.tendon_tension[j](0) - previous.tendon_tension[j](0);
        if (releasing) {
          EXPECT_LE(change, 1e-12) << "mu " << mu << ", T1 " << T1 << ", node " << j;
        } else {
          EXPECT_GE(change, -1e-12) << "mu " << mu << ", T1 " << T1 << ", node " << j;
        }
      }
      previous = solution;
    }
  }
}

// Lowering T1 from 5 N by 10 mN after a pull only lets a short piece at the base slide (where 4.99 e^{mu theta}
// lies below the pulled profile 5 e^{-mu theta5}, theta + theta5 < ln(5 / 4.99) / mu = 10 mrad): the tip moves
// less than the 10 mN share of the last 250 mN pull step would move it on a smooth response. The full-sliding rule
// jumped to the released branch there (centimetres).
TEST(FrictionStick, TheTipIsContinuousInTheCommandAtAReversal) {
  auto solver = makeForwardSolver(withFriction(0.2), SolverOptions{});
  RodSolution before_peak;
  for (int k = 1; k <= 19; ++k) {
    before_peak = solver->solve(Tensions(0.25 * k, 0, 0, 0));
    ASSERT_TRUE(before_peak.converged) << before_peak.message;
  }
  const RodSolution peak = solver->solve(Tensions(5, 0, 0, 0));
  ASSERT_TRUE(peak.converged) << peak.message;
  const RodSolution reversed = solver->solve(Tensions(4.99, 0, 0, 0));
  ASSERT_TRUE(reversed.converged) << reversed.message;
  EXPECT_EQ(solver->frictionState().sliding[0], TendonSliding::kReleased);
  const double pull_step = (peak.tipPosition() - before_peak.tipPosition()).norm();
  ASSERT_GT(pull_step, 1e-3);
  EXPECT_LT((reversed.tipPosition() - peak.tipPosition()).norm(), 0.04 * pull_step);
  // Distal of the sliding piece the tendon sticks: its tension is exactly the pulled one.
  EXPECT_EQ(reversed.tendon_tension.back()(0), peak.tendon_tension.back()(0));
}

// The profile is state of the limb: the same command from the same friction state gives the same shape, whether
// repeated (the tendons keep their base tensions and so their profiles), restored on the same solver after a trial
// solve, or set on a fresh solver.
TEST(FrictionStick, TheSameCommandFromTheSameStateGivesTheSameShape) {
  const LimbModel model = withFriction(0.2);
  auto solver = makeForwardSolver(model, SolverOptions{});
  for (const Tensions& T : {Tensions(2, 0, 1, 0), Tensions(6, 1, 3, 0), Tensions(4, 2, 1, 0.5)}) {
    ASSERT_TRUE(solver->solve(T).converged);
  }
  const FrictionState saved = solver->frictionState();
  ASSERT_EQ(saved.profile.size(), solver->profilePoints());
  const Tensions command(3, 2.5, 1, 0.5);
  const RodSolution first = solver->solve(command);
  ASSERT_TRUE(first.converged) << first.message;
  const FrictionState after_first = solver->frictionState();

  const RodSolution repeated = solver->solve(command);
  ASSERT_TRUE(repeated.converged) << repeated.message;
  EXPECT_LT((repeated.tipPosition() - first.tipPosition()).norm(), 1e-9);
  EXPECT_EQ(solver->frictionState().profile, after_first.profile);

  ASSERT_TRUE(solver->solve(Tensions(9, 0, 0, 9)).converged);  // a trial solve elsewhere
  solver->setFrictionState(saved);
  const RodSolution restored = solver->solve(command);
  ASSERT_TRUE(restored.converged) << restored.message;
  EXPECT_LT((restored.tipPosition() - first.tipPosition()).norm(), 1e-8);

  auto fresh = makeForwardSolver(model, SolverOptions{});
  fresh->setFrictionState(saved);
  const RodSolution replayed = fresh->solve(command);
  ASSERT_TRUE(replayed.converged) << replayed.message;
  EXPECT_LT((replayed.tipPosition() - first.tipPosition()).norm(), 1e-8);
  // Without its profile the state is another one (every tendon fully sliding): the shape differs.
  FrictionState without_profile = saved;
  without_profile.profile.clear();
  fresh->setFrictionState(without_profile);
  const RodSolution full_sliding = fresh->solve(command);
  ASSERT_TRUE(full_sliding.converged) << full_sliding.message;
  EXPECT_GT((full_sliding.tipPosition() - first.tipPosition()).norm(), 1e-4);
}

TEST(FrictionStick, AProfileThatDoesNotFitTheSolverIsRefused) {
  auto solver = makeForwardSolver(withFriction(0.2), SolverOptions{});
  ASSERT_TRUE(solver->solve(Tensions(3, 0, 0, 0)).converged);
  const FrictionState good = solver->frictionState();
  FrictionState state = good;
  state.profile.pop_back();
  try {
    solver->setFrictionState(state);
    FAIL() << "a profile one point short was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("profile has " + std::to_string(good.profile.size() - 1) + " points"),
              std::string::npos)
        << error.what();
  }
  state = good;
  state.profile[3](1) = -1.0;
  EXPECT_THROW(solver->setFrictionState(state), std::invalid_argument);
  state = good;
  state.profile[5](2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solver->setFrictionState(state), std::invalid_argument);
  // A refused state leaves the solver's as it was.
  EXPECT_EQ(solver->frictionState().profile, good.profile);
  // Without friction no profile is recorded.
  auto frictionless = makeForwardSolver(LimbModel{}, SolverOptions{});
  ASSERT_TRUE(frictionless->solve(Tensions(3, 0, 0, 0)).converged);
  EXPECT_TRUE(frictionless->frictionState().profile.empty());
}
