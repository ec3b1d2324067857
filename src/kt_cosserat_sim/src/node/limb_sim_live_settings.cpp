#include "limb_sim_live_settings.hpp"

#include <sstream>

namespace kt_cosserat_sim {
namespace limb_sim {

LimbSimLiveSettings liveSettings(const LimbSimParameters& p) { return {p.publish_rate, p.mocap.noise_std}; }

LimbSimLiveChange applyLiveSettings(const LimbSimParameters& current, const LimbSimLiveSettings& requested) {
  LimbSimLiveChange result{current, {}, std::nullopt};
  LimbSimParameters p = current;
  p.publish_rate = requested.publish_rate;
  p.mocap.noise_std = requested.mocap_noise_std;
  if (auto problem = p.validate()) {
    result.refused = *problem;
    return result;
  }
  if (p.publish_rate != current.publish_rate) {
    std::ostringstream out;
    out << "publish_rate " << current.publish_rate << " -> " << p.publish_rate << " Hz";
    result.changes.push_back(out.str());
  }
  if (p.mocap.noise_std != current.mocap.noise_std) {
    std::ostringstream out;
    out << "mocap_noise_std " << current.mocap.noise_std << " -> " << p.mocap.noise_std << " m";
    if (!p.mocap.enabled) out << " (no effect: mocap/enabled is false, kt/mocap/tip is not published)";
    result.changes.push_back(out.str());
  }
  result.parameters = p;
  return result;
}

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
