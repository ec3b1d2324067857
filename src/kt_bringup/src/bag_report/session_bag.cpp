#include "bag_report/session_bag.hpp"

#include "kt_cosserat_sim/bag_messages.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <filesystem>
#include <map>

namespace kt_bringup {

const char* const kGoalTopic = "/kt/goal";
const char* const kCommandTopic = "/kt/tendon_command";
const char* const kStateTopic = "/kt/limb_state";

namespace {

using kt_cosserat_sim::bag::BagError;
using kt_cosserat_sim::bag::readMessage;

template <class Message>
std::pair<std::string, std::string> typeOf() {
  return {ros::message_traits::DataType<Message>::value(), ros::message_traits::MD5Sum<Message>::value()};
}

// The topics' types in the bag, checked before any message is read: a topic of another type would otherwise be
// skipped (its messages are not of the type read).
std::string topicTypeProblem(rosbag::View& view) {
  const std::pair<const char*, std::pair<std::string, std::string>> expected[] = {
      {kGoalTopic, typeOf<geometry_msgs::PointStamped>()},
      {kCommandTopic, typeOf<kt_msgs::TendonForces>()},
      {kStateTopic, typeOf<kt_msgs::LimbState>()},
  };
  for (const rosbag::ConnectionInfo* connection : view.getConnections()) {
    for (const auto& [topic, type] : expected) {
      if (connection->topic != topic) continue;
      if (connection->datatype != type.first) {
        return "topic " + connection->topic + " has type " + connection->datatype + ", expected " + type.first;
      }
      if (connection->md5sum != type.second) {
        return "topic " + connection->topic + " has another definition of " + type.first + " (md5sum " +
               connection->md5sum + ", this build " + type.second + ")";
      }
    }
  }
  return {};
}

}  // namespace

SessionStreams readSessionBag(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw BagError(path + ": no such bag file");
  kt_cosserat_sim::bag::checkBagFile(path);
  SessionStreams streams;
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    rosbag::View view(bag, rosbag::TopicQuery({kGoalTopic, kCommandTopic, kStateTopic}));
    if (const std::string problem = topicTypeProblem(view); !problem.empty()) throw BagError(path + ": " + problem);
    std::map<std::string, std::size_t> counts;  // messages read per topic, to name a bad one
    for (const rosbag::MessageInstance& m : view) {
      const double time = m.getTime().toSec();
      const std::string where = path + ": " + m.getTopic() + " message " + std::to_string(++counts[m.getTopic()]);
      if (auto goal = readMessage<geometry_msgs::PointStamped>(m, where)) {
        streams.goals.push_back({time,
                                 static_cast<std::int64_t>(goal->header.stamp.toNSec()),
                                 goal->header.frame_id,
                                 {goal->point.x, goal->point.y, goal->point.z}});
      } else if (auto command = readMessage<kt_msgs::TendonForces>(m, where)) {
        CommandEvent c{time, static_cast<std::int64_t>(command->header.stamp.toNSec()), {}};
        std::copy(command->tension.begin(), command->tension.end(), c.tension.begin());
        streams.commands.push_back(c);
      } else if (auto state = readMessage<kt_msgs::LimbState>(m, where)) {
        StateEvent s{time, state->header.frame_id, {}, {}, static_cast<bool>(state->converged)};
        std::copy(state->tension.begin(), state->tension.end(), s.tension.begin());
        s.tip = {state->tip_pose.position.x, state->tip_pose.position.y, state->tip_pose.position.z};
        streams.states.push_back(s);
      }
    }
  } catch (const rosbag::BagException& e) {
    throw BagError(path + ": not a readable bag (" + e.what() + ")");
  } catch (const ros::Exception& e) {  // a message that does not deserialise
    throw BagError(path + ": a message cannot be read (" + e.what() + ")");
  }
  return streams;
}

}  // namespace kt_bringup
