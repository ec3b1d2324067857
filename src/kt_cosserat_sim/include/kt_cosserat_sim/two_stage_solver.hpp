// The two-stage scheme of the paper (section III-A, after Renda et al. 2012).
//
// Stage one solves the cut equilibrium (section_equilibrium.hpp) for the strains at every grid point, tip to base,
// with the distal load of the current shape; stage two integrates eq. 1 base to tip for R and p. Without gravity the
// distal load is zero and one pass is exact; with gravity the load depends on the shape and the two stages are
// iterated to a fixed point.
//
// Discretisation: nodes k = 0..N-1 at s_k = k h, h = L / (N - 1), plus a midpoint in each interval. The kinematics
// g' = g xi, xi = (v, u) with v = (1 + epsilon_3) e3 and u = (1 + epsilon_3) kappa (eq. 1), is integrated over each
// interval with the fourth-order Magnus step exp(h/6 (xi_0 + 4 xi_m + xi_1) + h^2/12 [xi_0, xi_1]), exact for a
// constant-curvature interval; the distal weight integrals use Simpson's rule on the same points.
//
// Tendon friction (tendon_friction.hpp): the cut at s_j carries the local tension T_i(s_j) = T_i(0) exp(-/+ mu
// theta_i(s_j)), and theta_i, the angle wrapped by the tendon path from the base, depends on the shape proximal to
// s_j, which stage one has not solved yet. The tension profile joins the distal loads in the fixed point of the two
// stages: stage one with the profile of the current shape, stage two, the profile of the new shape, iterated (with
// the same Anderson mixing) until neither the loads nor the profile change. theta_i is accumulated over the fine
// grid as the angle between successive unit tangents R t_i (exact for a tendon that turns in one plane, second order
// in h otherwise). Where a tendon sticks the profile is the previous converged one (the stick rule of
// tendon_friction.hpp), recorded on the same fine grid so that a tendon that keeps its base tension keeps exactly
// the profile, midpoints included. Without friction the profile is T_i everywhere and nothing is iterated for it.
#pragma once

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/lie_group.hpp"
#include "kt_cosserat_sim/section_equilibrium.hpp"
#include "kt_cosserat_sim/tapered_rod.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace kt_cosserat_sim {

class TwoStageSolver final : public ForwardSolver {
 public:
  TwoStageSolver(const LimbModel& model, const SolverOptions& options);

  void resetWarmStart() override;

 protected:
  RodSolution solveValid(const Tensions& tensions, const FrictionState& previous, FrictionState& next) override;
  void applyTolerance(double tolerance) override { options_.tolerance = tolerance; }

 private:
  // Everything on the fine grid of 2 (N - 1) + 1 points: nodes at even, midpoints at odd indices.
  struct State {
    std::vector<SectionStrain> strain;
    std::vector<RigidTransform> pose;
  };

  State straightState() const;
  void computeLoads(const State& state, std::vector<SectionLoad>& loads) const;
  // T_i(s_j) along the shape of `state` for the base tensions `tensions` from the friction state `previous`: the
  // capstan law of the directions `sliding` where the tendon slides, previous.profile where it sticks.
  void capstanProfile(const State& state, const Tensions& tensions, const FrictionState& previous,
                      const SlidingDirections& sliding, std::vector<Tensions>& tension) const;
  // Where Newton's method at each section starts: the previous solution there, or extrapolated from the two
  // distal sections just solved (better when the tensions changed).
  enum class StrainGuess { kPrevious, kFromNeighbours };

  // Stage one with the tension profile `tension` (T_i(s_j) at each point); returns false and sets `solution` when a
  // section cannot be solved.
  bool solveStrains(const std::vector<Tensions>& tension, const std::vector<SectionLoad>& loads, StrainGuess guess,
                    State& state, RodSolution& solution) const;
  // Stages one and two iterated to the fixed point of the shape-dependent weight and (with friction) tension
  // profile; `loads` and `tension` end as those of the final shape.
  bool iterateFixedPoint(const Tensions& tensions, const FrictionState& previous, const SlidingDirections& sliding,
                         State& state, std::vector<SectionLoad>& loads, std::vector<Tensions>& tension,
                         RodSolution& solution);
  void integratePoses(State& state) const;
  RodSolution assemble(const Tensions& tensions, const State& state, const std::vector<SectionLoad>& loads,
                       const std::vector<Tensions>& tension) const;

  struct AndersonHistory {
    Eigen::MatrixXd dF;  // differences of the residuals G(x) - x of successive iterates
    Eigen::MatrixXd dG;  // differences of G(x)
  };
  // A converged solve kept as a start for later ones: its shape, the tensions and sliding directions it was solved
  // for, and the fixed-point history that holds near it.
  struct WarmStart {
    State state;
    Tensions tensions;
    SlidingDirections sliding;
    AndersonHistory anderson;
    std::uint64_t last_used = 0;
  };
  // The kept solve whose tensions lie nearest `tensions` (within kWarmStartTensionChange), or nullptr.
  WarmStart* nearestWarmStart(const Tensions& tensions);
  // Where a converged solve is kept: the start it began from (now superseded), else a free or the least recently
  // used place.
  WarmStart& warmStartSlot(WarmStart* start);

  TaperedRod rod_;
  SolverOptions options_;
  double h_;  // node spacing
  std::vector<CrossSection> sections_;
  std::vector<double> weight_beyond_;  // W(s_j)
  // The last few converged solves (with friction; two_stage_solver.cpp): interleaved sequences of commands, such as
  // the pulls and releases of a maneuver search, each warm-start from their own.
  std::vector<WarmStart> warm_;
  std::size_t warm_starts_;  // how many are kept
  std::uint64_t solve_count_ = 0;
  // The tension profile enters the fixed point scaled by the largest tendon offset, as the moment (N m) that a
  // tension error makes: Anderson's least squares and the tolerance then weigh it like the loads.
  double tension_scale_;
  AndersonHistory anderson_;  // the history of the solve under way
};

}  // namespace kt_cosserat_sim
