// Capstan friction of the tendons in their sheaths (issue 11; off by default: LimbModel::tendon_friction = 0).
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
// The direction is state: it depends on how the base tension got where it is, which makes the limb's shape depend
// on its history (hysteresis). nextFrictionState is the rule from one command to the next.
#pragma once

#include "kt_cosserat_sim/limb_parameters.hpp"

#include <array>

namespace kt_cosserat_sim {

enum class TendonSliding { kPulled, kReleased };

using SlidingDirections = std::array<TendonSliding, kTendonCount>;

// The friction state carried from one solve to the next: each tendon's sliding direction and the base tension it was
// last solved for. Initially every tendon is pulled at zero tension: from rest a tension can only rise.
struct FrictionState {
  SlidingDirections sliding = {TendonSliding::kPulled, TendonSliding::kPulled, TendonSliding::kPulled,
                               TendonSliding::kPulled};
  Tensions base_tensions = Tensions::Zero();
};

// The state after commanding `tensions` from `previous`: a tendon whose base tension rose is pulled, one whose
// tension fell is released, one whose tension is exactly unchanged keeps its last direction.
FrictionState nextFrictionState(const FrictionState& previous, const Tensions& tensions);

// T_i(s) = T_i(0) exp(-/+ mu theta) of the capstan law above.
double capstanTension(double base_tension, TendonSliding sliding, double mu, double theta);

const char* toString(TendonSliding sliding);

}  // namespace kt_cosserat_sim
