// kt_reach: sends one ReachTip goal to kt_inverse_node (action kt/reach_tip in the caller's namespace), prints each
// feedback and the result, and exits with the result's status (inverse_node.md, "ReachTip action"):
//   0 REACHED, 3 UNREACHABLE (as kt_ik), 4 NOT_REACHED, 5 FAILED, 6 REJECTED, 7 PREEMPTED,
//   8 no server or no result within --timeout (the goal is then cancelled), 2 bad arguments, 1 anything else.
#include "kt_common/cli.hpp"
#include "kt_common/numbers.hpp"

#include <actionlib/client/simple_action_client.h>
#include <kt_msgs/ReachTipAction.h>
#include <ros/ros.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace {

constexpr int kBadArguments = 2, kTimedOut = 8;

struct Arguments {
  kt_msgs::ReachTipGoal goal;
  double timeout = 30.0;  // s, for the server and the result together
};

const char* const kUsage =
    "usage: kt_reach X Y Z [--frame F] [--tolerance M] [--max-commands N] [--redundancy R] [--timeout S]\n"
    "  drives the tip to (X, Y, Z) m in frame F (default limb_base) through kt_inverse_node's kt/reach_tip action;\n"
    "  --tolerance M (m, 0: the node's), --max-commands N (0: the node's steps_per_waypoint), --redundancy R\n"
    "  (min_tension, min_change, pretension=N; empty: the node's), --timeout S (s, default 30).\n"
    "  exit status: 0 reached, 3 unreachable, 4 not reached, 5 failed, 6 rejected, 7 preempted, 8 timed out,\n"
    "  2 bad arguments\n";

// The arguments after the program name (ROS remappings already removed), or the problem.
std::optional<Arguments> parse(const std::vector<std::string>& args, std::string& problem, bool& help) {
  using kt_common::cli::UsageError;
  Arguments a;
  a.goal.target.header.frame_id = "limb_base";
  std::vector<double> xyz;
  kt_common::cli::ArgParser parser;
  // A value the option refuses; an option's values are checked as the node checks them.
  const auto refuse = [](const std::string& flag, const std::string& value) {
    return UsageError("bad option or value: " + flag + " '" + value + "'");
  };
  parser.option("--frame", [&](const std::string& value) {
    if (value.empty()) throw refuse("--frame", value);
    a.goal.target.header.frame_id = value;
  });
  parser.option("--redundancy", [&](const std::string& value) { a.goal.redundancy = value; });
  parser.option("--tolerance", [&](const std::string& value) {
    const std::optional<double> number = kt_common::parseFiniteDouble(value);
    if (!number || *number < 0.0) throw refuse("--tolerance", value);
    a.goal.tolerance = *number;
  });
  parser.option("--timeout", [&](const std::string& value) {
    const std::optional<double> number = kt_common::parseFiniteDouble(value);
    if (!number || *number <= 0.0) throw refuse("--timeout", value);
    a.timeout = *number;
  });
  parser.option("--max-commands", [&](const std::string& value) {
    const std::optional<int> count = kt_common::parseInt(value);
    if (!count || *count < 0) throw refuse("--max-commands", value);
    a.goal.max_commands = *count;
  });
  // The coordinates, negative ones included.
  parser.positionals(
      [&xyz](const std::string& arg) {
        const std::optional<double> v = kt_common::parseFiniteDouble(arg);
        if (!v) throw UsageError("'" + arg + "' is not a finite number (m)");
        xyz.push_back(*v);
      },
      [](const std::string& arg) { return arg.rfind("--", 0) != 0; });
  problem = parser.parse(args, help);
  if (!problem.empty() || help) return std::nullopt;
  if (xyz.size() != 3) return problem = "expected the three coordinates X Y Z of the target", std::nullopt;
  a.goal.target.point.x = xyz[0];
  a.goal.target.point.y = xyz[1];
  a.goal.target.point.z = xyz[2];
  return a;
}

const char* statusName(unsigned status) {
  switch (status) {
    case kt_msgs::ReachTipResult::REACHED: return "REACHED";
    case kt_msgs::ReachTipResult::NOT_REACHED: return "NOT_REACHED";
    case kt_msgs::ReachTipResult::UNREACHABLE: return "UNREACHABLE";
    case kt_msgs::ReachTipResult::FAILED: return "FAILED";
    case kt_msgs::ReachTipResult::REJECTED: return "REJECTED";
    case kt_msgs::ReachTipResult::PREEMPTED: return "PREEMPTED";
  }
  return "UNKNOWN";
}

int exitStatus(unsigned status) {
  switch (status) {
    case kt_msgs::ReachTipResult::REACHED: return 0;
    case kt_msgs::ReachTipResult::UNREACHABLE: return 3;
    case kt_msgs::ReachTipResult::NOT_REACHED: return 4;
    case kt_msgs::ReachTipResult::FAILED: return 5;
    case kt_msgs::ReachTipResult::REJECTED: return 6;
    case kt_msgs::ReachTipResult::PREEMPTED: return 7;
  }
  return 1;
}

// Prints each feedback (on the client's spin thread) and lets the result wait for the feedback of its last command:
// actionlib sends feedback and results on separate topics, so the result can arrive first.
class FeedbackPrinter {
 public:
  void print(const kt_msgs::ReachTipFeedback::ConstPtr& f) {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::printf("feedback: commands %d, measured tip %.6f %.6f %.6f m, error %.6f m\n", f->commands, f->measured_tip.x,
                f->measured_tip.y, f->measured_tip.z, f->error);
    std::fflush(stdout);
    commands_ = std::max(commands_, static_cast<int>(f->commands));
    printed_.notify_all();
  }
  /// Returns once the feedback of command `commands` is printed, or after `patience`.
  void awaitCommand(int commands, std::chrono::milliseconds patience) {
    std::unique_lock<std::mutex> lock(mutex_);
    printed_.wait_for(lock, patience, [&] { return commands_ >= commands; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable printed_;
  int commands_ = 0;
};

// The longest wait for the last command's feedback after the result (it is published before the result, so it is
// in flight; a goal that ended before its last command's limb state has none).
constexpr std::chrono::milliseconds kLateFeedback(500);

void printResult(const kt_msgs::ReachTipResult& r) {
  std::printf("status: %s\n", statusName(r.status));
  if (!r.message.empty()) std::printf("message: %s\n", r.message.c_str());
  std::printf("final_tip: %.6f %.6f %.6f m\nerror: %.6f m\nreachable: %s\nnearest_distance: %.6g m\n", r.final_tip.x,
              r.final_tip.y, r.final_tip.z, r.error, r.reachable ? "true" : "false", r.nearest_distance);
  std::printf("tension: %.4f %.4f %.4f %.4f N\ncommands: %d\nmaneuvers: %d\n", r.tension[0], r.tension[1], r.tension[2],
              r.tension[3], r.commands, r.maneuvers);
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "kt_reach", ros::init_options::AnonymousName);
  std::string problem;
  const std::vector<std::string> args(argv + (argc > 0 ? 1 : 0), argv + argc);
  bool help = false;
  const std::optional<Arguments> a = parse(args, problem, help);
  if (help) return std::fputs(kUsage, stdout), 0;
  if (!a) {
    std::fprintf(stderr, "kt_reach: %s\n%s", problem.c_str(), kUsage);
    return kBadArguments;
  }
  FeedbackPrinter feedback;  // outlives the client's spin thread
  actionlib::SimpleActionClient<kt_msgs::ReachTipAction> client("kt/reach_tip", true);
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(a->timeout);
  if (!client.waitForServer(ros::Duration(a->timeout))) {
    std::fprintf(stderr, "kt_reach: no action server kt/reach_tip within %g s\n", a->timeout);
    return kTimedOut;
  }
  client.sendGoal(a->goal, {}, {}, [&feedback](const kt_msgs::ReachTipFeedback::ConstPtr& f) { feedback.print(f); });
  const double left = (deadline - ros::WallTime::now()).toSec();
  if (!client.waitForResult(ros::Duration(std::max(left, 1e-3)))) {
    if (!ros::ok()) return 1;  // interrupted
    client.cancelGoal();
    std::fprintf(stderr, "kt_reach: no result within %g s; the goal was cancelled\n", a->timeout);
    return kTimedOut;
  }
  const kt_msgs::ReachTipResult::ConstPtr result = client.getResult();
  // A goal actionlib ended without the node's answer (recalled, lost) has an empty result, whose status 0 is REACHED.
  const actionlib::SimpleClientGoalState state = client.getState();
  if (!result || (state != actionlib::SimpleClientGoalState::SUCCEEDED && result->status == result->REACHED)) {
    std::fprintf(stderr, "kt_reach: the goal ended %s without a result of kt_inverse_node\n", state.toString().c_str());
    return 1;
  }
  feedback.awaitCommand(result->commands, kLateFeedback);
  printResult(*result);
  return exitStatus(result->status);
}
