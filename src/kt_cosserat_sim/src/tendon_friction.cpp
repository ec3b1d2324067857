#include "kt_cosserat_sim/tendon_friction.hpp"

#include <algorithm>
#include <cmath>

namespace kt_cosserat_sim {

FrictionState nextFrictionState(const FrictionState& previous, const Tensions& tensions) {
  FrictionState next = previous;
  for (int i = 0; i < kTendonCount; ++i) {
    if (tensions(i) > previous.base_tensions(i)) next.sliding[i] = TendonSliding::kPulled;
    if (tensions(i) < previous.base_tensions(i)) next.sliding[i] = TendonSliding::kReleased;
  }
  next.base_tensions = tensions;
  return next;
}

double capstanTension(double base_tension, TendonSliding sliding, double mu, double theta) {
  const double sign = sliding == TendonSliding::kPulled ? -1.0 : 1.0;
  return base_tension * std::exp(sign * mu * theta);
}

double stickSlipTension(double capstan, TendonSliding sliding, double previous) {
  return sliding == TendonSliding::kReleased ? std::min(capstan, previous) : std::max(capstan, previous);
}

const char* toString(TendonSliding sliding) { return sliding == TendonSliding::kPulled ? "pulled" : "released"; }

}  // namespace kt_cosserat_sim
