// Capstan friction of the tendons in their sheaths (off by default: LimbModel::tendon_friction = 0).
//
// A tendon sliding in a curved sheath presses on it with the normal force T |t_i'| per unit length (t_i the unit
// tangent of the tendon path p_i = p + R r_i) and Coulomb friction mu times that opposes the sliding. With the
// tension T_i(s) along tendon i, the tendon's own balance along its tangent gives dT_i/ds = -/+ mu T_i |dt_i/ds|,
// the capstan (Euler-Eytelwein) law
//   T_i(s) = T_i(0) exp(-/+ mu theta_i(s)),   theta_i(s) = int_0^s |dt_i/dsigma| dsigma,
// theta_i the angle the tendon path has wrapped from the base to s. The sign is the sliding direction:
//   pulled   (the actuator pulls it in, the tendon slides toward the base): friction points distally, the tension
//            decays from the base, T_i(s) = T_i(0) exp(-mu theta_i(s));
//   released (it pays out, the tendon slides toward the tip): the tension grows, T_i(s) = T_i(0) exp(+mu theta_i(s)).
// T_i(0) is the commanded (base) tension. How it enters the rod's equilibrium is in section_equilibrium.hpp: the cut
// at s carries the local tension T_i(s) (the free body of the distal rod with its piece of tendon), so the
// distributed tendon loads and the point load at the disc (s = L) use T_i(s) instead of a constant T_i.
//
// The law holds where the tendon slides. A Coulomb tendon sticks where friction can hold it: after a reversal only the
// part near the base slides, the rest keeps the tension it had (the stick, or envelope, rule). With P_i(s) the
// profile of the last converged solve,
//   released: T_i(s) = min(P_i(s), T_i(0) exp(+mu theta_i(s)))   (the tension can only fall; it pays out),
//   pulled:   T_i(s) = max(P_i(s), T_i(0) exp(-mu theta_i(s)))   (the tension can only rise; it is drawn in),
// and a tendon whose base tension did not change keeps P_i. From rest P = 0, and the first pull is the plain law.
// Without the stick rule a release slid the whole tendon outward: the tip tension jumped up by e^{2 mu theta} and
// the distal end coiled (limb_model.md).
//
// The direction and the profile are state: they depend on how the base tension got where it is, which makes the
// limb's shape depend on its history (hysteresis). nextFrictionState is the direction rule from one command to the
// next; a converged solve (ForwardSolver::solve) records the profile.
#pragma once

#include "kt_cosserat_sim/limb_parameters.hpp"

#include <array>
#include <vector>

namespace kt_cosserat_sim {

enum class TendonSliding { kPulled, kReleased };

using SlidingDirections = std::array<TendonSliding, kTendonCount>;

// The friction state carried from one solve to the next: each tendon's sliding direction, the base tension it was
// last solved for and the tension profile that solve left. Initially every tendon is pulled at zero tension with
// no profile: the limb at rest, from where a tension can only rise.
struct FrictionState {
  SlidingDirections sliding = {TendonSliding::kPulled, TendonSliding::kPulled, TendonSliding::kPulled,
                               TendonSliding::kPulled};
  Tensions base_tensions = Tensions::Zero();
  // T_i(s) at each point of the solver's grid (the two-stage solver: its N nodes and the N - 1 midpoints between
  // them, base to tip), as the last converged solve with friction left it. Empty: no recorded profile, each tendon
  // is taken as sliding along its whole length in its direction (the plain capstan law); at zero base tensions
  // that is the limb at rest. A caller that builds a state from directions and tensions alone gets that.
  std::vector<Tensions> profile = {};
};

// The state after commanding `tensions` from `previous`: a tendon whose base tension rose is pulled, one whose
// tension fell is released, one whose tension is exactly unchanged keeps its last direction. The profile is copied
// unchanged: only a converged solve, which knows the shape, replaces it.
FrictionState nextFrictionState(const FrictionState& previous, const Tensions& tensions);

// T_i(s) = T_i(0) exp(-/+ mu theta) of the capstan law above.
double capstanTension(double base_tension, TendonSliding sliding, double mu, double theta);

// The stick rule above at one point: the sliding tension `capstan` (capstanTension) where it lies below (released)
// or above (pulled) the previous tension there, the previous tension where the tendon sticks.
double stickSlipTension(double capstan, TendonSliding sliding, double previous);

const char* toString(TendonSliding sliding);

}  // namespace kt_cosserat_sim
