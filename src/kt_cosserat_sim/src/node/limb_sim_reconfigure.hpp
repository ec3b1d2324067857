// limb_sim_node's dynamic_reconfigure server (cfg/LimbSim.cfg, on the node's private namespace): started from the
// node's loaded parameters (its defaults and current values are those, so dynparam and `rosparam get` show what the
// node runs), each request checked by applyLiveSettings (limb_sim_live_settings.hpp) and handed to the node, or
// refused with the previous values kept; each change or refusal is logged naming the old and the new values. Its
// /diagnostics status "<node>: live parameters" (1 Hz) shows the live values and what the last request did.
#pragma once

#include "limb_sim_live_settings.hpp"

#include <kt_cosserat_sim/LimbSimConfig.h>

#include <dynamic_reconfigure/server.h>
#include <ros/node_handle.h>
#include <ros/publisher.h>
#include <ros/timer.h>
#include <boost/thread/recursive_mutex.hpp>

#include <cstdint>
#include <functional>
#include <string>

namespace kt_cosserat_sim {
namespace limb_sim {

class LimbSimReconfigure {
 public:
  /// Takes an accepted set (its new parameters) at once.
  using Accept = std::function<void(const LimbSimParameters&)>;

  LimbSimReconfigure(const ros::NodeHandle& private_nh, const LimbSimParameters& current, Accept accept);

 private:
  void onRequest(LimbSimConfig& config, std::uint32_t level);
  void onDiagnostics(const ros::TimerEvent&);

  ros::NodeHandle private_nh_;
  LimbSimParameters current_;
  Accept accept_;
  std::string last_ = "none";
  bool refused_ = false;  // the last request was refused
  ros::Publisher diagnostics_pub_;
  ros::Timer diagnostics_timer_;
  boost::recursive_mutex mutex_;                       // the server's: updateConfig() must not run during an update
  dynamic_reconfigure::Server<LimbSimConfig> server_;  // after the members its callback uses
};

}  // namespace limb_sim
}  // namespace kt_cosserat_sim
