// kt_bag_report: the tracking error of a recorded inverse-kinematics session (record.launch), offline.
//
//   kt_bag_report BAG [--csv FILE]
//
// Reads /kt/goal (geometry_msgs/PointStamped), /kt/tendon_command (kt_msgs/TendonForces) and /kt/limb_state
// (kt_msgs/LimbState), pairs each goal with the limb state that follows its command (bag_report/tracking.hpp) and
// prints one CSV line per goal and a summary (mean, std, max in mm) on stdout; --csv also writes them to FILE.
// Exit status: 0 report printed; 1 usage error, missing or unreadable bag, or a bag without those topics.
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

int usage(const std::string& problem) {
  std::cerr << "kt_bag_report: " << problem << "\nusage: kt_bag_report BAG [--csv FILE]\n";
  return 1;
}

int run(const std::string& bag_path, const std::string& csv_path) {
  if (!std::filesystem::is_regular_file(bag_path)) {
    std::cerr << "kt_bag_report: " << bag_path << ": no such bag file\n";
    return 1;
  }
  std::vector<GoalEvent> goals;
  std::vector<CommandEvent> commands;
  std::vector<StateEvent> states;
  try {
    rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
    rosbag::View view(bag, rosbag::TopicQuery({kGoalTopic, kCommandTopic, kStateTopic}));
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
  if (!csv_path.empty()) writeTrackingReport(csv_path, rows);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string bag_path, csv_path;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << "usage: kt_bag_report BAG [--csv FILE]\n"
                   "Tracking error per goal of a bag recorded by record.launch (/kt/goal, /kt/tendon_command,\n"
                   "/kt/limb_state), as CSV, then a summary line: mean, std, max in mm. --csv FILE also writes it.\n";
      return 0;
    }
    if (arg == "--csv") {
      if (++i == argc) return usage("--csv needs a file name");
      csv_path = argv[i];
    } else if (!arg.empty() && arg[0] == '-') {
      return usage("unknown option " + arg);
    } else if (bag_path.empty()) {
      bag_path = arg;
    } else {
      return usage("more than one bag given");
    }
  }
  if (bag_path.empty()) return usage("no bag given");
  try {
    return run(bag_path, csv_path);
  } catch (const std::exception& e) {
    std::cerr << "kt_bag_report: " << e.what() << '\n';
    return 1;
  }
}
