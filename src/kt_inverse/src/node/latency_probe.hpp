// Goal -> command latency of a running kt_inverse_node (with a limb publishing kt/limb_state), measured by
// kt_inverse_latency (latency_tool.cpp, its own process: goals and commands cross roscpp's TCP) and by the nodelet
// kt_inverse/LatencyNodelet (latency_nodelet.cpp, inside the node's nodelet manager: shared pointers, no TCP).
// Goals go to kt/goal, each stamped with the time it is sent, cycling through reachable tips; the node copies a
// goal's stamp into its commands, so the first command of each goal on kt/tendon_command is matched to it by
// header.stamp. The figure is receive time - goal stamp.
#pragma once

#include <ros/node_handle.h>

#include <functional>
#include <string>

namespace kt_inverse {
namespace latency {

struct LatencyRun {
  int count = 500;   // goals
  double rate = 50;  // goals per second
  std::string frame = "limb_base";
};

struct LatencyReport {
  bool ok = false;
  std::string text;  // "sent N, matched M; latency ... us: mean, median, p99, max", or why there is no figure
};

/// Describes what is wrong with the run's settings; empty when they are usable.
std::string runProblem(const LatencyRun& run);

/// Waits (at most 30 s) for a node on kt/goal and kt/tendon_command of nh, sends run.count goals at run.rate Hz
/// (published as shared pointers: no copy within a process), waits 1 s for the last commands. The commands' callbacks
/// run on nh's callback queue, which something else must serve (a spinner, the nodelet manager). Stops early when
/// keep_going() turns false.
LatencyReport measureLatency(ros::NodeHandle& nh, const LatencyRun& run, const std::function<bool()>& keep_going);

}  // namespace latency
}  // namespace kt_inverse
