// kt_inverse_node's dynamic_reconfigure server (cfg/InverseNode.cfg, on the node's private namespace): started from
// the node's loaded parameters (its defaults and current values are those, so dynparam and `rosparam get` show what
// the node runs), each request checked by applyLiveSettings (inverse_node_live_settings.hpp) and handed to the node,
// or refused with the previous values kept. Each change or refusal is logged naming the old and the new values.
#pragma once

#include "inverse_node_live_settings.hpp"

#include <kt_inverse/InverseNodeConfig.h>

#include <dynamic_reconfigure/server.h>
#include <ros/node_handle.h>
#include <boost/thread/recursive_mutex.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace kt_inverse {
namespace inverse_node {

class InverseNodeReconfigure {
 public:
  /// Takes an accepted set (its new parameters); returns why the node cannot take it (then nothing changes).
  using Accept = std::function<std::optional<std::string>(const InverseNodeParameters&)>;

  InverseNodeReconfigure(const ros::NodeHandle& private_nh, const InverseNodeParameters& current, Accept accept);

  /// What the last request did ("tolerance 0.002 -> 0.001; ...", "refused: ..."), or "none" before the first.
  const std::string& last() const { return last_; }

 private:
  void onRequest(InverseNodeConfig& config, std::uint32_t level);

  ros::NodeHandle private_nh_;
  InverseNodeParameters current_;
  Accept accept_;
  std::string last_ = "none";
  boost::recursive_mutex mutex_;                           // the server's: updateConfig() must not run during an update
  dynamic_reconfigure::Server<InverseNodeConfig> server_;  // after the members its callback uses
};

}  // namespace inverse_node
}  // namespace kt_inverse
