// play_to_end: `rosbag play ~bag ARGS...` that ends the roslaunch which started it once the bag has been played, as
// Ctrl-C does (end_parent_launch.hpp), ~end_delay seconds after the bag's end, so that a normal end prints no
// "REQUIRED process has died". launch/replay.launch runs it with exit_at_end:=true, required. The bag is checked
// first (kt_cosserat_sim's checkBagFile: rosbag play reports a missing or unreadable bag and still exits 0): a bad
// one, or a failed play, exits 1 at once with the reason, which ends such a launch with roslaunch's error. Ctrl-C or
// a shutdown while it plays stops rosbag (same process group) and exits 0.
//   ~bag        the bag file (required)
//   ~end_delay  s from the bag's end to the launch's end, in [0, 3600]  (default 2)
// Usage (as a node): play_to_end _bag:=FILE [ROSBAG_PLAY_OPTIONS...]
#include "end_parent_launch.hpp"

#include "kt_cosserat_sim/bag_file_check.hpp"
#include "kt_cosserat_sim/ros_parameter_reader.hpp"

#include <ros/ros.h>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

extern char** environ;

namespace {

constexpr double kMaxEndDelay = 3600.0;  // s

// Runs `rosbag play args...` and waits for it: its exit status, 128 + the signal that ended it, or 127 when it could
// not be started.
int playBag(const std::vector<std::string>& args) {
  std::vector<std::string> words = {"rosbag", "play"};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  pid_t child = 0;
  const int spawned = posix_spawnp(&child, "rosbag", nullptr, nullptr, argv.data(), environ);
  if (spawned != 0) {
    ROS_ERROR("play_to_end: cannot start rosbag play: %s", std::strerror(spawned));
    return 127;
  }
  int status = 0;
  while (waitpid(child, &status, 0) < 0) {
    if (errno != EINTR) return 127;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "play_to_end");  // removes the remappings (__name:=, __log:=) roslaunch passes
  ros::NodeHandle private_nh("~");
  double end_delay = 2.0;
  std::string bag;
  try {
    kt_cosserat_sim::ros_params::Reader reader(private_nh);
    reader.get("end_delay", end_delay);
    reader.get("bag", bag);
    if (!std::isfinite(end_delay) || end_delay < 0.0 || end_delay > kMaxEndDelay) {
      throw std::invalid_argument("~end_delay = " + std::to_string(end_delay) + " s must be in [0, 3600]");
    }
    if (bag.empty()) throw std::invalid_argument("~bag (the bag file to play) is not set");
    if (!std::filesystem::exists(bag)) throw std::invalid_argument(bag + ": no such bag file");
    // A FIFO or a device would block rosbag or never end.
    if (!std::filesystem::is_regular_file(bag)) throw std::invalid_argument(bag + ": not a regular file");
    kt_cosserat_sim::bag::checkBagFile(bag);
  } catch (const std::exception& e) {
    ROS_FATAL("play_to_end: %s", e.what());
    return 1;
  }
  std::vector<std::string> args = {bag};
  args.insert(args.end(), argv + 1, argv + argc);
  const int status = playBag(args);
  if (!ros::ok()) return 0;  // stopped while playing: Ctrl-C, or the launch ending
  if (status != 0) {
    ROS_FATAL("play_to_end: rosbag play exited with status %d", status);
    return 1;
  }
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(end_delay);
  while (ros::ok() && ros::WallTime::now() < end) ros::WallDuration(0.05).sleep();
  if (!ros::ok()) return 0;
  ROS_INFO("play_to_end: the bag has been played");
  // Exiting at once would make a `required` player's normal end a reported death.
  if (kt_bringup::endParentLaunch("play_to_end")) kt_bringup::waitForLaunchShutdown(30.0);
  return 0;
}
