// kt_bag_report: the tracking error of a recorded inverse-kinematics session (record.launch), offline.
//
//   kt_bag_report BAG [--csv FILE [--force]]
//
// Reads /kt/goal (geometry_msgs/PointStamped), /kt/tendon_command (kt_msgs/TendonForces) and /kt/limb_state
// (kt_msgs/LimbState), pairs each goal with the limb state that follows its command (bag_report/tracking.hpp) and
// prints one CSV line per goal and a summary (mean, std, max in mm) on stdout; --csv also writes them to FILE (with
// output_file.hpp's rules: an existing FILE only with --force, never the bag itself, a device or a FIFO).
// Exit status: 0 report printed; 1 usage error, a refused --csv, a missing or unreadable bag, a bag without those
// topics or with one of another type, a crafted bag (session_bag.hpp: its structure and messages are checked
// against bounds before anything is allocated).
#include "bag_report/session_bag.hpp"
#include "bag_report/tracking.hpp"
#include "kt_common/cli.hpp"

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace {

using namespace kt_bringup;

const char* const kUsage = "usage: kt_bag_report BAG [--csv FILE [--force]]\n";

int usage(const std::string& problem) {
  std::cerr << "kt_bag_report: " << problem << "\n" << kUsage;
  return 1;
}

int run(const std::string& bag_path, const kt_common::OutputTarget& csv) {
  if (!std::filesystem::is_regular_file(bag_path)) {
    std::cerr << "kt_bag_report: " << bag_path << ": no such bag file\n";
    return 1;
  }
  if (!csv.path.empty()) {
    if (auto problem = kt_common::outputProblem(csv)) {
      std::cerr << "kt_bag_report: --csv: " << *problem << '\n';
      return 1;
    }
  }
  SessionStreams session;
  try {
    session = readSessionBag(bag_path);
  } catch (const kt_cosserat_sim::bag::BagError& e) {
    std::cerr << "kt_bag_report: " << e.what() << '\n';
    return 1;
  }
  std::string missing;
  if (session.goals.empty()) missing += std::string(" ") + kGoalTopic;
  if (session.commands.empty()) missing += std::string(" ") + kCommandTopic;
  if (session.states.empty()) missing += std::string(" ") + kStateTopic;
  if (!missing.empty()) {
    std::cerr << "kt_bag_report: " << bag_path << " has no messages on" << missing
              << " (record them with: roslaunch kt_bringup record.launch)\n";
    return 1;
  }
  const std::vector<TrackingRow> rows = pairTracking(session.goals, session.commands, session.states);
  writeTrackingCsv(std::cout, rows);
  std::cout << "# " << summaryLine(summarize(rows)) << std::endl;
  if (!csv.path.empty()) writeTrackingReport(csv, rows);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string bag_path;
  kt_common::OutputTarget csv;
  kt_common::cli::ArgParser parser;
  parser.option("--csv", kt_common::cli::nonEmpty("--csv", [&csv](const std::string& path) { csv.path = path; }),
                "--csv needs a file name");
  parser.flag("--force", csv.force);
  parser.positionals([&bag_path](const std::string& bag) {
    if (!bag_path.empty()) throw kt_common::cli::UsageError("more than one bag given");
    bag_path = bag;
  });
  parser.unknownMessage([](const std::string& argument) { return "unknown option " + argument; });
  bool help = false;
  const std::string problem = parser.parse(std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc), help);
  if (help) {
    std::cout << kUsage
              << "Tracking error per goal of a bag recorded by record.launch (/kt/goal, /kt/tendon_command,\n"
                 "/kt/limb_state), as CSV, then a summary line: mean, std, max in mm. A goal or tip that is not\n"
                 "finite is never counted as reached.\n"
                 "  --csv FILE             also write the report to FILE (never the bag itself, a device or a FIFO)\n"
              << kt_common::forceFlagHelp();
    return 0;
  }
  if (!problem.empty()) return usage(problem);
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
