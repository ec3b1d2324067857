// kt_bag_report: the tracking error of a recorded inverse-kinematics session (record.launch), offline.
//
//   kt_bag_report BAG [--csv FILE [--force]]
//
// Reads /kt/goal (geometry_msgs/PointStamped), /kt/tendon_command (kt_msgs/TendonForces) and /kt/limb_state
// (kt_msgs/LimbState), pairs each goal with the limb state that follows its command (bag_report/tracking.hpp) and
// prints one CSV line per goal and a summary (mean, std, max in mm) on stdout; --csv also writes them to FILE (with
// output_file.hpp's rules: an existing FILE only with --force, never the bag itself, a device or a FIFO).
// Exit status: 0 report printed; 1 usage error, a refused --csv, a missing or unreadable bag, a bag without those
// topics or with one of another type.
#include "bag_report/tracking.hpp"

#include <geometry_msgs/PointStamped.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace {

using namespace kt_bringup;

const char* const kGoalTopic = "/kt/goal";
const char* const kCommandTopic = "/kt/tendon_command";
const char* const kStateTopic = "/kt/limb_state";

const char* const kUsage = "usage: kt_bag_report BAG [--csv FILE [--force]]\n";

int usage(const std::string& problem) {
  std::cerr << "kt_bag_report: " << problem << "\n" << kUsage;
  return 1;
}

// The topics' types in the bag, checked before any message is read: a topic of another type would otherwise be
// skipped (its messages do not instantiate) or fail deep in the deserialiser ("Buffer Overrun").
std::string topicTypeProblem(rosbag::View& view) {
  const std::pair<const char*, std::pair<std::string, std::string>> expected[] = {
      {kGoalTopic,
       {ros::message_traits::DataType<geometry_msgs::PointStamped>::value(),
        ros::message_traits::MD5Sum<geometry_msgs::PointStamped>::value()}},
      {kCommandTopic,
       {ros::message_traits::DataType<kt_msgs::TendonForces>::value(),
        ros::message_traits::MD5Sum<kt_msgs::TendonForces>::value()}},
      {kStateTopic,
       {ros::message_traits::DataType<kt_msgs::LimbState>::value(),
        ros::message_traits::MD5Sum<kt_msgs::LimbState>::value()}},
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

int run(const std::string& bag_path, const kt_cosserat_sim::cli::OutputTarget& csv) {
  if (!std::filesystem::is_regular_file(bag_path)) {
    std::cerr << "kt_bag_report: " << bag_path << ": no such bag file\n";
    return 1;
  }
  if (!csv.path.empty()) {
    if (auto problem = kt_cosserat_sim::cli::outputProblem(csv)) {
      std::cerr << "kt_bag_report: --csv: " << *problem << '\n';
      return 1;
    }
  }
  std::vector<GoalEvent> goals;
  std::vector<CommandEvent> commands;
  std::vector<StateEvent> states;
  try {
    rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
    rosbag::View view(bag, rosbag::TopicQuery({kGoalTopic, kCommandTopic, kStateTopic}));
    if (const std::string problem = topicTypeProblem(view); !problem.empty()) {
      std::cerr << "kt_bag_report: " << bag_path << ": " << problem << '\n';
      return 1;
    }
    for (const rosbag::MessageInstance& m : view) {
      const double time = m.getTime().toSec();
      if (auto goal = m.instantiate<geometry_msgs::PointStamped>()) {
        goals.push_back({time,
                         static_cast<std::int64_t>(goal->header.stamp.toNSec()),
                         goal->header.frame_id,
                         {goal->point.x, goal->point.y, goal->point.z}});
      } else if (auto command = m.instantiate<kt_msgs::TendonForces>()) {
        CommandEvent c{time, static_cast<std::int64_t>(command->header.stamp.toNSec()), {}};
        std::copy(command->tension.begin(), command->tension.end(), c.tension.begin());
        commands.push_back(c);
      } else if (auto state = m.instantiate<kt_msgs::LimbState>()) {
        StateEvent s{time, state->header.frame_id, {}, {}, static_cast<bool>(state->converged)};
        std::copy(state->tension.begin(), state->tension.end(), s.tension.begin());
        s.tip = {state->tip_pose.position.x, state->tip_pose.position.y, state->tip_pose.position.z};
        states.push_back(s);
      }
    }
  } catch (const rosbag::BagException& e) {
    std::cerr << "kt_bag_report: " << bag_path << ": not a readable bag (" << e.what() << ")\n";
    return 1;
  } catch (const ros::Exception& e) {  // a message that does not deserialise, e.g. a truncated chunk
    std::cerr << "kt_bag_report: " << bag_path << ": a message cannot be read (" << e.what() << ")\n";
    return 1;
  }
  std::string missing;
  if (goals.empty()) missing += std::string(" ") + kGoalTopic;
  if (commands.empty()) missing += std::string(" ") + kCommandTopic;
  if (states.empty()) missing += std::string(" ") + kStateTopic;
  if (!missing.empty()) {
    std::cerr << "kt_bag_report: " << bag_path << " has no messages on" << missing
              << " (record them with: roslaunch kt_bringup record.launch)\n";
    return 1;
  }
  const std::vector<TrackingRow> rows = pairTracking(goals, commands, states);
  writeTrackingCsv(std::cout, rows);
  std::cout << "# " << summaryLine(summarize(rows)) << std::endl;
  if (!csv.path.empty()) writeTrackingReport(csv, rows);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string bag_path;
  kt_cosserat_sim::cli::OutputTarget csv;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage
                << "Tracking error per goal of a bag recorded by record.launch (/kt/goal, /kt/tendon_command,\n"
                   "/kt/limb_state), as CSV, then a summary line: mean, std, max in mm. A goal or tip that is not\n"
                   "finite is never counted as reached.\n"
                   "  --csv FILE             also write the report to FILE (never the bag itself, a device or a FIFO)\n"
                << kt_cosserat_sim::cli::forceFlagHelp();
      return 0;
    }
    if (arg == "--csv") {
      if (++i == argc) return usage("--csv needs a file name");
      csv.path = argv[i];
      if (csv.path.empty()) return usage("--csv needs a file name");
    } else if (arg == "--force") {
      csv.force = true;
    } else if (!arg.empty() && arg[0] == '-') {
      return usage("unknown option " + arg);
    } else if (bag_path.empty()) {
      bag_path = arg;
    } else {
      return usage("more than one bag given");
    }
  }
  if (bag_path.empty()) return usage("no bag given");
  csv.inputs = {bag_path};
  csv.create_folders = true;
  try {
    return run(bag_path, csv);
  } catch (const std::exception& e) {
    std::cerr << "kt_bag_report: " << e.what() << '\n';
    return 1;
  }
}
