#include "kt_cosserat_sim/calibration_bag.hpp"

#include "kt_cosserat_sim/bag_messages.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <sstream>

namespace kt_cosserat_sim {
namespace calibration {
namespace {

template <class Message>
bool isType(const rosbag::ConnectionInfo& connection) {
  return connection.datatype == ros::message_traits::DataType<Message>::value() &&
         connection.md5sum == ros::message_traits::MD5Sum<Message>::value();
}

// The topic's type in the bag, one of the two accepted, checked before reading (a message of another type would
// fail deep in the deserialiser); a topic without messages is refused with the bag's topics.
template <class A, class B>
void checkTopic(rosbag::Bag& bag, const std::string& topic, const std::string& path) {
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  for (const rosbag::ConnectionInfo* connection : view.getConnections()) {
    if (!isType<A>(*connection) && !isType<B>(*connection)) {
      throw SampleError(path + ": topic " + topic + " has type " + connection->datatype + " (md5sum " +
                        connection->md5sum + "), expected " + ros::message_traits::DataType<A>::value() + " or " +
                        ros::message_traits::DataType<B>::value() + " of this build");
    }
  }
  if (view.size() == 0) {
    std::string topics;
    rosbag::View all(bag);
    for (const rosbag::ConnectionInfo* connection : all.getConnections()) {
      topics += " " + connection->topic + " (" + connection->datatype + ")";
    }
    throw SampleError(path + ": no messages on " + topic + "; the bag has" + (topics.empty() ? " none" : topics));
  }
}

Tensions jointTensions(const sensor_msgs::JointState& state, double time, const std::string& topic) {
  Tensions tensions;
  for (int i = 0; i < kTendonCount; ++i) {
    const std::string name = "tendon" + std::to_string(i + 1);
    const auto at = std::find(state.name.begin(), state.name.end(), name);
    const auto index = static_cast<std::size_t>(at - state.name.begin());
    if (at == state.name.end() || index >= state.effort.size()) {
      std::ostringstream out;
      out << topic << " at t = " << time << " s: no effort for joint " << name
          << " (sensor_msgs/JointState with names tendon1..tendon4, effort = tension in N)";
      throw SampleError(out.str());
    }
    tensions(i) = state.effort[index];
  }
  return tensions;
}

}  // namespace

BagSeries readCalibrationBag(const std::string& path, const std::string& tension_topic, const std::string& tip_topic) {
  if (!std::filesystem::is_regular_file(path)) throw SampleError(path + ": no such bag file");
  BagSeries series;
  try {
    bag::checkBagFile(path);
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    checkTopic<kt_msgs::TendonForces, sensor_msgs::JointState>(bag, tension_topic, path);
    checkTopic<geometry_msgs::PoseStamped, kt_msgs::LimbState>(bag, tip_topic, path);
    rosbag::View view(bag, rosbag::TopicQuery({tension_topic, tip_topic}));
    bool have_frame = false;
    std::map<std::string, std::size_t> counts;  // messages read per topic, to name a bad one
    for (const rosbag::MessageInstance& m : view) {
      const double time = m.getTime().toSec();
      const std::string where = path + ": " + m.getTopic() + " message " + std::to_string(++counts[m.getTopic()]);
      std::string frame;
      if (m.getTopic() == tension_topic) {
        if (auto forces = bag::readMessage<kt_msgs::TendonForces>(m, where)) {
          series.tensions.push_back({time, Tensions(Tensions::Map(forces->tension.data()))});
        } else if (auto joints = bag::readMessage<sensor_msgs::JointState>(m, where)) {
          series.tensions.push_back({time, jointTensions(*joints, time, tension_topic)});
        }
      }
      if (m.getTopic() == tip_topic) {
        if (auto pose = bag::readMessage<geometry_msgs::PoseStamped>(m, where)) {
          series.tips.push_back({time, {pose->pose.position.x, pose->pose.position.y, pose->pose.position.z}});
          frame = pose->header.frame_id;
        } else if (auto state = bag::readMessage<kt_msgs::LimbState>(m, where)) {
          const auto& p = state->tip_pose.position;
          series.tips.push_back({time, {p.x, p.y, p.z}});
          frame = state->header.frame_id;
        } else {
          continue;
        }
        if (have_frame && frame != series.tip_frame) {
          throw SampleError(path + ": " + tip_topic + " has tips in frames '" + series.tip_frame + "' and '" + frame +
                            "'; calibrate one frame at a time");
        }
        series.tip_frame = frame;
        have_frame = true;
      }
    }
  } catch (const bag::BagError& e) {
    throw SampleError(e.what());
  } catch (const rosbag::BagException& e) {
    throw SampleError(path + ": not a readable bag (" + e.what() + ")");
  } catch (const ros::Exception& e) {  // a message that does not deserialise, e.g. a truncated chunk
    throw SampleError(path + ": a message cannot be read (" + e.what() + ")");
  }
  return series;
}

}  // namespace calibration
}  // namespace kt_cosserat_sim
