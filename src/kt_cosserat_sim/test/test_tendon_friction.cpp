// Capstan friction of the tendons (tendon_friction.hpp): the sliding-direction rule, the closed-form planar case,
// mu = 0 as today's model, and the hysteresis that friction makes.
#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/limb_parameters.hpp"
#include "kt_cosserat_sim/tendon_friction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

using namespace kt_cosserat_sim;

namespace {

constexpr TendonSliding kPulled = TendonSliding::kPulled;
constexpr TendonSliding kReleased = TendonSliding::kReleased;

LimbModel withFriction(LimbModel model, double mu) {
  model.tendon_friction = mu;
  return model;
}

// T1 from 0 up to `peak` and back down to 0 in steps of `step`, the other tendons slack.
std::vector<Tensions> rampOfTendonOne(double peak, double step) {
  std::vector<Tensions> ramp;
  const int steps = static_cast<int>(std::lround(peak / step));
  for (int k = 0; k <= steps; ++k) ramp.push_back(Tensions(k * step, 0, 0, 0));
  for (int k = steps - 1; k >= 0; --k) ramp.push_back(Tensions(k * step, 0, 0, 0));
  return ramp;
}

}  // namespace

TEST(FrictionState, StartsPulledAtRest) {
  const FrictionState rest;
  for (TendonSliding sliding : rest.sliding) EXPECT_EQ(sliding, kPulled);
  EXPECT_EQ(rest.base_tensions, Tensions::Zero());
}

TEST(FrictionState, RisingIsPulledFallingIsReleasedUnchangedKeepsItsDirection) {
  FrictionState state;
  state = nextFrictionState(state, Tensions(2, 1, 0, 3));
  EXPECT_EQ(state.sliding, (SlidingDirections{kPulled, kPulled, kPulled, kPulled}));
  EXPECT_EQ(state.base_tensions, Tensions(2, 1, 0, 3));
  state = nextFrictionState(state, Tensions(1, 1, 0.5, 2));
  EXPECT_EQ(state.sliding, (SlidingDirections{kReleased, kPulled, kPulled, kReleased}));
  // Unchanged tensions keep the direction they had, released or pulled.
  state = nextFrictionState(state, Tensions(1, 4, 0.5, 2));
  EXPECT_EQ(state.sliding, (SlidingDirections{kReleased, kPulled, kPulled, kReleased}));
  state = nextFrictionState(state, Tensions(1.5, 3, 0.5, 2));
  EXPECT_EQ(state.sliding, (SlidingDirections{kPulled, kReleased, kPulled, kReleased}));
}

TEST(FrictionState, CapstanLawDecaysWhenPulledAndGrowsWhenReleased) {
  EXPECT_DOUBLE_EQ(capstanTension(5.0, kPulled, 0.2, 1.5), 5.0 * std::exp(-0.3));
  EXPECT_DOUBLE_EQ(capstanTension(5.0, kReleased, 0.2, 1.5), 5.0 * std::exp(0.3));
  EXPECT_EQ(capstanTension(5.0, kReleased, 0.0, 1.5), 5.0);
  EXPECT_EQ(capstanTension(5.0, kPulled, 0.3, 0.0), 5.0);
}

TEST(FrictionParameters, MuOutsideZeroToOneIsRefusedByName) {
  for (double mu : {-0.1, 1.5, std::nan("")}) {
    const auto problem = validate(withFriction(LimbModel{}, mu));
    ASSERT_TRUE(problem.has_value()) << mu;
    EXPECT_NE(problem->find("tendon_friction"), std::string::npos) << *problem;
  }
  EXPECT_FALSE(validate(withFriction(LimbModel{}, 1.0)).has_value());
  EXPECT_THROW(makeForwardSolver(withFriction(LimbModel{}, 2.0), SolverOptions{}), std::invalid_argument);
}

TEST(FrictionParameters, TheShootingSolverRefusesFriction) {
  try {
    makeForwardSolver(withFriction(LimbModel{}, 0.2), SolverOptions{}, SolverKind::kShooting);
    FAIL() << "the shooting solver accepted tendon friction";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("frictionless"), std::string::npos) << e.what();
  }
}

// Tips of the solver at commit 5de1d77 (before tendon friction existed), printed with %.17g by a program that solves
// this sequence with one solver per model (warm starts as here): T1 up 0..5 N and down again, then three mixed
// commands. With mu = 0 the sliding directions turn over along it and must change nothing.
struct GoldenTip {
  Tensions T;
  Eigen::Vector3d tip;
};

TEST(FrictionZero, ReproducesTheFrictionlessSolverToOnePicometre) {
  const std::vector<GoldenTip> water = {
      {{0, 0, 0, 0}, {0.59999999999999998, 0, 0}},
      {{1, 0, 0, 0}, {0.56988895182247978, 0.12898757804074684, 0}},
      {{2, 0, 0, 0}, {0.48692649163270352, 0.22796126084221593, 0}},
      {{3, 0, 0, 0}, {0.37455947661929773, 0.27237745311243478, 0}},
      {{4, 0, 0, 0}, {0.27237346555775804, 0.25553238883648882, 0}},
      {{5, 0, 0, 0}, {0.21891910820915819, 0.2064785080090363, 0}},
      {{4, 0, 0, 0}, {0.27237346235818755, 0.25553238844512566, 0}},
      {{3, 0, 0, 0}, {0.37455947652798821, 0.27237745331555624, 0}},
      {{2, 0, 0, 0}, {0.4869264923637594, 0.22796126028205457, 0}},
      {{1, 0, 0, 0}, {0.56988895428800168, 0.12898757302168856, 0}},
      {{0, 0, 0, 0}, {0.59999999999999998, 1.1977293526845101e-10, 0}},
      {{2, 7, 6, 0}, {0.1695832939346435, -0.098262386231406013, 0.17195938847268283}},
      {{8, 3, 0, 2}, {0.1695874205646053, 0.19652355632759461, 0.024566645408450001}},
      {{8, 3, 0, 2.5}, {0.17151785198067648, 0.19743929051568698, 0.012340495397270985}},
  };
  const std::vector<GoldenTip> no_gravity = {
      {{0, 0, 0, 0}, {0.59999999999999998, 0, 0}},
      {{1, 0, 0, 0}, {0.54221950899717619, 0.18612310652351619, 0}},
      {{2, 0, 0, 0}, {0.4031018215813425, 0.29574678361882362, 0}},
      {{3, 0, 0, 0}, {0.25878848220488276, 0.30493848090879483, 0}},
      {{4, 0, 0, 0}, {0.17082847485268604, 0.25181969880625182, 0}},
      {{5, 0, 0, 0}, {0.1474769140934489, 0.19843499124291952, 0}},
      {{4, 0, 0, 0}, {0.17082847485268604, 0.25181969880625182, 0}},
      {{3, 0, 0, 0}, {0.25878848220488276, 0.30493848090879483, 0}},
      {{2, 0, 0, 0}, {0.4031018215813425, 0.29574678361882362, 0}},
      {{1, 0, 0, 0}, {0.54221950899717619, 0.18612310652351619, 0}},
      {{0, 0, 0, 0}, {0.59999999999999998, 0, 0}},
      {{2, 7, 6, 0}, {0.10998597944309428, -0.098387813325493081, 0.17217887372337903}},
      {{8, 3, 0, 2}, {0.10999071969399206, 0.19677565739422817, 0.024598258705956673}},
      {{8, 3, 0, 2.5}, {0.11174018298656027, 0.19812794736801509, 0.012383585645439631}},
  };
  const std::vector<GoldenTip> extensible = {
      {{0, 0, 0, 0}, {0.60098099988293974, 0, 0}},
      {{1, 0, 0, 0}, {0.56320764226657227, 0.12536136492815261, 0}},
      {{2, 0, 0, 0}, {0.48012415604842534, 0.21699433507240576, 0}},
      {{3, 0, 0, 0}, {0.37629269257779935, 0.26024067741945983, 0}},
      {{4, 0, 0, 0}, {0.28041115125899407, 0.25583855148640755, 0}},
      {{5, 0, 0, 0}, {0.21515359430021669, 0.22199378231146261, 0}},
      {{4, 0, 0, 0}, {0.28041115123260263, 0.25583855148778223, 0}},
      {{3, 0, 0, 0}, {0.37629269257081727, 0.26024067742521029, 0}},
      {{2, 0, 0, 0}, {0.48012415573604705, 0.216994333799437, 0}},
      {{1, 0, 0, 0}, {0.5632076417968096, 0.12536136637282938, 0}},
      {{0, 0, 0, 0}, {0.60098099988248554, -3.2817287844415774e-11, 0}},
      {{2, 7, 6, 0}, {0.13359292143104598, -0.079702639231369637, 0.1394790462236436}},
      {{8, 3, 0, 2}, {0.14190629275622441, 0.15514472763888768, 0.019395635208720632}},
      {{8, 3, 0, 2.5}, {0.13983776613793122, 0.15754010790276318, 0.0098474713002702878}},
  };
  LimbModel dry;
  dry.environment.gravity = 0.0;
  LimbModel extensible_model;
  extensible_model.axial_law = AxialLaw::kExtensible;
  const std::pair<LimbModel, const std::vector<GoldenTip>*> cases[] = {
      {LimbModel{}, &water}, {dry, &no_gravity}, {extensible_model, &extensible}};
  for (const auto& [model, golden] : cases) {
    auto solver = makeForwardSolver(withFriction(model, 0.0), SolverOptions{});
    for (const GoldenTip& expected : *golden) {
      const RodSolution solution = solver->solve(expected.T);
      ASSERT_TRUE(solution.converged) << solution.message;
      EXPECT_LT((solution.tipPosition() - expected.tip).norm(), 1e-12) << expected.T.transpose();
      for (const Tensions& T : solution.tendon_tension) EXPECT_EQ(T, expected.T);
    }
  }
}

// A vanishing mu goes through the friction fixed point and must land on the frictionless shape.
TEST(FrictionZero, TheFrictionIterationTendsToTheFrictionlessShape) {
  auto frictionless = makeForwardSolver(LimbModel{}, SolverOptions{});
  auto tiny = makeForwardSolver(withFriction(LimbModel{}, 1e-12), SolverOptions{});
  for (const Tensions& T : {Tensions(3, 0, 0, 0), Tensions(2, 7, 6, 0), Tensions(8, 3, 0, 2)}) {
    const RodSolution a = frictionless->solve(T);
    const RodSolution b = tiny->solve(T);
    ASSERT_TRUE(a.converged && b.converged) << b.message;
    EXPECT_LT((a.tipPosition() - b.tipPosition()).norm(), 1e-9) << T.transpose();
  }
}

// A uniform cylinder with one tendon at the constant offset r and no gravity bends in the tendon's plane, the tendon
// parallel to the backbone in the section frame, so |t_i'| = kappa and the cut gives E I kappa(s) = T(s) r. With
// the capstan law T(s) = T0 exp(-/+ mu theta(s)), theta(s) = int_0^s kappa, and c = T0 r / (E I):
//   theta' = c exp(-/+ mu theta)  =>  T(s) = T0 / (1 +/- mu c s),  kappa(s) = c / (1 +/- mu c s),
// and the backbone is the planar curve of tangent angle theta(s) = +/- ln(1 +/- mu c s) / mu (no longer an arc).
class CapstanArc : public ::testing::TestWithParam<std::tuple<int, double, TendonSliding>> {};

TEST_P(CapstanArc, MatchesTheClosedFormTensionCurvatureAndTip) {
  const auto [tendon, tension, sliding] = GetParam();
  constexpr double mu = 0.3;
  LimbModel model = withFriction(LimbModel{}, mu);
  model.geometry.tip_diameter = model.geometry.base_diameter;
  model.geometry.tendon_offset_tip = model.geometry.tendon_offset_base;
  model.environment.gravity = 0.0;
  auto solver = makeForwardSolver(model, SolverOptions{});
  Tensions T = Tensions::Zero();
  T(tendon) = tension;
  FrictionState state;
  if (sliding == kReleased) {
    // Released: come down to T from above.
    state.base_tensions = Tensions::Constant(model.max_tension);
  }
  solver->setFrictionState(state);
  const RodSolution solution = solver->solve(T);
  ASSERT_TRUE(solution.converged) << solution.message;
  EXPECT_EQ(solver->frictionState().sliding[tendon], sliding);

  const double radius = 0.5 * model.geometry.base_diameter;
  const double EI = model.material.youngs_modulus * M_PI * std::pow(radius, 4) / 4.0;
  const double c = tension * model.geometry.tendon_offset_base / EI;
  const double sign = sliding == kPulled ? 1.0 : -1.0;
  auto denominator = [&](double s) { return 1.0 + sign * mu * c * s; };
  for (std::size_t k = 0; k < solution.nodeCount(); ++k) {
    const double s = solution.s[k];
    EXPECT_NEAR(solution.tendon_tension[k](tendon), tension / denominator(s), 1e-6 * tension) << "s = " << s;
    EXPECT_NEAR(solution.u[k].norm(), c / denominator(s), 1e-6 * c) << "s = " << s;
  }
  // The tip: the integral of (cos theta, sin theta) by Simpson's rule on a fine grid, independent of the solver.
  const double L = model.geometry.length;
  constexpr int kIntervals = 20000;
  double axial = 0.0;
  double lateral = 0.0;
  for (int k = 0; k <= kIntervals; ++k) {
    const double s = L * k / kIntervals;
    const double theta = sign * std::log(denominator(s)) / mu;
    const double weight = (k == 0 || k == kIntervals) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    axial += weight * std::cos(theta);
    lateral += weight * std::sin(theta);
  }
  axial *= L / (3.0 * kIntervals);
  lateral *= L / (3.0 * kIntervals);
  const double angle = model.geometry.tendon_angle[tendon];
  const Eigen::Vector3d expected(axial, lateral * std::cos(angle), lateral * std::sin(angle));
  EXPECT_LT((solution.tipPosition() - expected).norm(), 1e-6) << solution.tipPosition().transpose();
}

INSTANTIATE_TEST_SUITE_P(EachTendon, CapstanArc,
                         ::testing::Combine(::testing::Values(0, 1, 2, 3), ::testing::Values(4.0, 8.0),
                                            ::testing::Values(kPulled, kReleased)));

// The friction state the solver carries: the same command gives another shape when it was reached by pulling than
// by releasing, and repeating a command keeps the shape of the state it came with.
TEST(FrictionSolver, TheShapeDependsOnTheDirectionTheTensionCameFrom) {
  auto solver = makeForwardSolver(withFriction(LimbModel{}, 0.2), SolverOptions{});
  ASSERT_TRUE(solver->solve(Tensions(2, 0, 0, 0)).converged);
  const RodSolution pulled = solver->solve(Tensions(3, 0, 0, 0));
  ASSERT_TRUE(pulled.converged) << pulled.message;
  EXPECT_EQ(solver->frictionState().sliding[0], kPulled);
  const RodSolution at_four = solver->solve(Tensions(4, 0, 0, 0));
  ASSERT_TRUE(at_four.converged) << at_four.message;
  const RodSolution released = solver->solve(Tensions(3, 0, 0, 0));
  ASSERT_TRUE(released.converged) << released.message;
  EXPECT_EQ(solver->frictionState().sliding[0], kReleased);
  // Released from 4 N, the tendon slides from the base out to where 3 e^{mu theta} meets the profile the pull to
  // 4 N left, 4 e^{-mu theta4}, and sticks beyond it with that profile: min(4 e^{-mu theta4}, 3 e^{mu theta}). So
  // its tension nowhere exceeds the 4 N profile, the sliding piece is a run from the base, and the tip keeps the
  // tip tension of 4 N, which exceeds the 3 N pulled one (4 e^{-mu theta4(L)} > 3 e^{-mu theta3(L)}).
  EXPECT_EQ(released.tendon_tension.front()(0), 3.0);
  bool sticking = false;
  for (std::size_t k = 0; k < released.nodeCount(); ++k) {
    const double stuck = at_four.tendon_tension[k](0);
    EXPECT_LE(released.tendon_tension[k](0), stuck) << "node " << k;
    if (released.tendon_tension[k](0) == stuck) sticking = true;
    if (sticking) {
      EXPECT_EQ(released.tendon_tension[k](0), stuck) << "slides again at node " << k;
    }
  }
  EXPECT_EQ(released.tendon_tension.back()(0), at_four.tendon_tension.back()(0));
  EXPECT_LT(pulled.tendon_tension.back()(0), 3.0);
  EXPECT_GT(released.tendon_tension.back()(0), pulled.tendon_tension.back()(0));
  // The higher tension of the released tendon bends the limb more: the tip nearer the base along the rest axis x.
  EXPECT_LT(released.tipPosition().x(), pulled.tipPosition().x() - 1e-3);
  const RodSolution repeated = solver->solve(Tensions(3, 0, 0, 0));
  ASSERT_TRUE(repeated.converged);
  EXPECT_EQ(solver->frictionState().sliding[0], kReleased);
  EXPECT_LT((repeated.tipPosition() - released.tipPosition()).norm(), 1e-8);
  // A rejected command leaves the state as it was.
  EXPECT_EQ(solver->solve(Tensions(-1, 0, 0, 0)).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(solver->frictionState().base_tensions, Tensions(3, 0, 0, 0));
}

// Hysteresis: the tip x for T1 ramped 0 -> 5 -> 0 N differs between the way up (pulled) and down (released); the
// loop area, the integral of x dT1 around the ramp (trapezoids), is positive with friction and vanishes without.
double loopArea(double mu, double& largest_gap) {
  auto solver = makeForwardSolver(withFriction(LimbModel{}, mu), SolverOptions{});
  const std::vector<Tensions> ramp = rampOfTendonOne(5.0, 0.25);
  std::vector<double> x;
  for (const Tensions& T : ramp) {
    const RodSolution solution = solver->solve(T);
    EXPECT_TRUE(solution.converged) << solution.message;
    x.push_back(solution.tipPosition().x());
  }
  double area = 0.0;
  for (std::size_t k = 1; k < ramp.size(); ++k) area += 0.5 * (x[k] + x[k - 1]) * (ramp[k](0) - ramp[k - 1](0));
  largest_gap = 0.0;
  const std::size_t n = ramp.size();
  for (std::size_t k = 0; k < n / 2; ++k) largest_gap = std::max(largest_gap, std::abs(x[k] - x[n - 1 - k]));
  return area;
}

TEST(FrictionSolver, RampingTendonOneUpAndDownMakesAHysteresisLoop) {
  double gap = 0.0;
  // Up, pulled, the tendon bends the limb less: x stays larger on the way up, the loop runs x dT > 0.
  const double area = loopArea(0.2, gap);
  EXPECT_GT(area, 1e-3) << "N m";
  EXPECT_GT(gap, 5e-3) << "m";
  // At mu = 0.3 the reversal at 5 N once drove a mixed tension profile below zero and a cut failed to converge.
  double gap_strong = 0.0;
  EXPECT_GT(loopArea(0.3, gap_strong), area);
  double gap_frictionless = 0.0;
  EXPECT_LT(std::abs(loopArea(0.0, gap_frictionless)), 1e-8);
  EXPECT_LT(gap_frictionless, 1e-8);
}

// A random walk of the four tensions (0.5 N standard deviation a step, reflected into [0, 10] N) at mu = 0.2 in
// water, the kind of sequence the trajectory episodes are: every step converges.
TEST(FrictionSolver, EveryStepOfAWalkConverges) {
  auto solver = makeForwardSolver(withFriction(LimbModel{}, 0.2), SolverOptions{});
  std::mt19937 random(11);
  std::normal_distribution<double> step(0.0, 0.5);
  Tensions T = Tensions::Zero();
  for (int k = 0; k < 200; ++k) {
    for (int i = 0; i < kTendonCount; ++i) {
      const double moved = std::abs(T(i) + step(random));
      T(i) = moved > 10.0 ? 20.0 - moved : moved;
    }
    const RodSolution solution = solver->solve(T);
    ASSERT_TRUE(solution.converged) << "step " << k << ": " << solution.message;
  }
}

// Trial solves that alternate between two commands far apart, each from a saved state (the pull from rest and the
// release of a maneuver search): each one warm-starts from the earlier solve of its own command, so after its first
// solve each converges at once (the kept shape is already in equilibrium), and the tips are those of cold solves.
TEST(FrictionSolver, AlternatingTrialSolvesEachWarmStartFromTheirOwn) {
  const LimbModel model = withFriction(LimbModel{}, 0.2);
  auto solver = makeForwardSolver(model, SolverOptions{});
  const FrictionState rest;
  const Tensions P(6.5, 1.0, 0.0, 4.0), F(2.0, 1.0, 0.0, 0.5);
  solver->solve(P);
  const FrictionState pulled = solver->frictionState();
  auto cold = makeForwardSolver(model, SolverOptions{});
  const auto coldTip = [&](const FrictionState& from, const Tensions& T) {
    cold->resetWarmStart();
    cold->setFrictionState(from);
    return cold->solve(T).tipPosition();
  };
  const Eigen::Vector3d pull_tip = coldTip(rest, P), release_tip = coldTip(pulled, F);
  for (int k = 0; k < 3; ++k) {
    solver->setFrictionState(rest);
    const RodSolution pull = solver->solve(P);
    solver->setFrictionState(pulled);
    const RodSolution release = solver->solve(F);
    ASSERT_TRUE(pull.converged && release.converged) << pull.message << release.message;
    EXPECT_EQ(pull.iterations, 1) << "round " << k;
    if (k > 0) {
      EXPECT_EQ(release.iterations, 1) << "round " << k;
    }
    EXPECT_LT((pull.tipPosition() - pull_tip).norm(), 1e-8);
    EXPECT_LT((release.tipPosition() - release_tip).norm(), 1e-8);
  }
}

// A solve at a loose tolerance, then the same command at the limb's from the start it left (a search's trial, then
// its answer solved again): the tip of a cold solve at the limb's tolerance, in fewer iterations than that cold solve.
// The loose tip itself is farther off.
TEST(FrictionSolver, ALooseSolveThenTheLimbsToleranceGivesTheLimbsTip) {
  const LimbModel model = withFriction(LimbModel{}, 0.2);
  const SolverOptions limb;
  auto solver = makeForwardSolver(model, limb);
  auto cold = makeForwardSolver(model, limb);
  const Tensions P(6.5, 1.0, 0.0, 4.0);
  const RodSolution exact = cold->solve(P);
  ASSERT_TRUE(exact.converged) << exact.message;
  solver->setTolerance(1e-6);
  const RodSolution loose = solver->solve(P);
  solver->setFrictionState(FrictionState{});
  solver->setTolerance(limb.tolerance);
  const RodSolution again = solver->solve(P);
  ASSERT_TRUE(loose.converged && again.converged) << loose.message << again.message;
  EXPECT_GT((loose.tipPosition() - exact.tipPosition()).norm(), 1e-8);
  EXPECT_LT((again.tipPosition() - exact.tipPosition()).norm(), 5e-9);
  EXPECT_LT(again.iterations, exact.iterations);
  EXPECT_EQ(solver->frictionState().base_tensions, P);
}

TEST(FrictionSolver, SetToleranceRejectsToleranceOutsideItsRangeAndKeepsTheOld) {
  for (const SolverKind kind : {SolverKind::kTwoStage, SolverKind::kShooting}) {
    // The shooting solver is frictionless only.
    const LimbModel model = kind == SolverKind::kShooting ? LimbModel{} : withFriction(LimbModel{}, 0.2);
    auto solver = makeForwardSolver(model, SolverOptions{}, kind);
    const Tensions T(2.0, 0.0, 0.0, 1.0);
    const Eigen::Vector3d before = solver->solve(T).tipPosition();
    for (const double bad : {0.0, -1e-9, 1e-2, std::nan("")}) {
      EXPECT_THROW(solver->setTolerance(bad), std::invalid_argument) << bad;
    }
    solver->resetWarmStart();
    solver->setFrictionState(FrictionState{});
    EXPECT_LT((solver->solve(T).tipPosition() - before).norm(), 1e-9);
  }
}
