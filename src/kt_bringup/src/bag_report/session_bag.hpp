// The message streams of a recorded inverse-kinematics session (record.launch), read from its bag for kt_bag_report:
// /kt/goal (geometry_msgs/PointStamped), /kt/tendon_command (kt_msgs/TendonForces), /kt/limb_state
// (kt_msgs/LimbState). The bag's structure is checked before rosbag opens it and each message before it is built
// (kt_cosserat_sim/bag_file_check.hpp, bag_messages.hpp: their bounds), so that a crafted bag is refused with its
// record or message named instead of crashing or filling memory.
#pragma once

#include "bag_report/tracking.hpp"
#include "kt_cosserat_sim/bag_file_check.hpp"

#include <string>
#include <vector>

namespace kt_bringup {

extern const char* const kGoalTopic;
extern const char* const kCommandTopic;
extern const char* const kStateTopic;

struct SessionStreams {
  std::vector<GoalEvent> goals;
  std::vector<CommandEvent> commands;
  std::vector<StateEvent> states;
};

// Throws kt_cosserat_sim::bag::BagError ("<bag>: <problem>"): not a regular file, not a bag rosbag reads safely, a
// topic of another type or definition, a message outside the bounds. Topics that are absent give empty streams.
SessionStreams readSessionBag(const std::string& path);

}  // namespace kt_bringup
