// tendon_sequence_player: drives the simulated limb through a scripted tendon sequence. For every step it publishes
// the tensions on kt/tendon_command, waits for the kt/limb_state that reports them, and records the tip; at the end
// it writes the record as CSV, has printed it as a table, and exits (0: every step answered; 1: otherwise).
//
// Parameters (private):
//   ~sequence_file    CSV of steps "label,T1,T2,T3,T4" in N (required; see tendon_sequence.hpp)
//   ~output_file      where the record goes (required); folders are created; "~" and relative paths resolved; an
//                     existing record is replaced, a device, FIFO, symbolic link or the sequence file refused
//   ~max_tension      N, steps above it are rejected as bad input (default: the simulator's
//                     limb_sim_node/max_tension when set, else 10)
//   ~hold             s to stay at each step after its state arrived, for whoever watches (default 0)
//   ~startup_timeout  s to wait for the simulator (default 30)
//   ~subscribers      subscribers of kt/tendon_command to wait for before the first step (default 1: the simulator);
//                     a recorder that must hold every command is one more (a connection is made asynchronously
//                     after the player advertises, so a step published earlier never reaches it)
//   ~step_timeout     s to wait for the state of one step (default 10)
//   ~end_launch       once every step is answered and the record written, end the roslaunch that started the
//                     player as Ctrl-C does (end_parent_launch.hpp), then exit 0 when roslaunch stops it (default
//                     false)
#include "end_parent_launch.hpp"
#include "tendon_sequence.hpp"

#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>

#include <cmath>
#include <cstdint>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>

namespace {

using kt_bringup::TendonStep;
using kt_bringup::TipRecord;

class Player {
 public:
  explicit Player(ros::NodeHandle& nh) {
    command_pub_ = nh.advertise<kt_msgs::TendonForces>("kt/tendon_command", 10);
    state_sub_ = nh.subscribe("kt/limb_state", 50, &Player::onState, this, ros::TransportHints().tcpNoDelay());
  }

  // True once `subscribers` nodes (the simulator among them) listen to our commands and a state has arrived.
  bool waitForSimulator(int subscribers, double timeout) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::ok() && ros::WallTime::now() < end) {
      ros::spinOnce();
      if (command_pub_.getNumSubscribers() >= static_cast<std::uint32_t>(subscribers) && have_state_) return true;
      ros::WallDuration(0.01).sleep();
    }
    return false;
  }

  // Publishes the step and returns the first state after it whose tensions are the step's; nothing on timeout.
  std::optional<kt_msgs::LimbState> play(const TendonStep& step, double timeout) {
    ros::spinOnce();
    waiting_for_ = step.tension;
    answer_.reset();
    kt_msgs::TendonForces command;
    command.header.stamp = ros::Time::now();
    for (int i = 0; i < kt_bringup::kTendonCount; ++i) command.tension[i] = step.tension[i];
    command_pub_.publish(command);
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::ok() && !answer_ && ros::WallTime::now() < end) {
      ros::WallDuration(0.001).sleep();
      ros::spinOnce();
    }
    waiting_for_.reset();
    return answer_;
  }

  const kt_msgs::LimbState& lastState() const { return last_state_; }

 private:
  void onState(const kt_msgs::LimbState& state) {
    last_state_ = state;
    have_state_ = true;
    if (!waiting_for_ || answer_) return;
    for (int i = 0; i < kt_bringup::kTendonCount; ++i) {
      if (state.tension[i] != (*waiting_for_)[i]) return;
    }
    answer_ = state;
  }

  ros::Publisher command_pub_;
  ros::Subscriber state_sub_;
  std::optional<std::array<double, kt_bringup::kTendonCount>> waiting_for_;
  std::optional<kt_msgs::LimbState> answer_;
  kt_msgs::LimbState last_state_;
  bool have_state_ = false;
};

std::string requiredString(const ros::NodeHandle& pnh, const std::string& key) {
  std::string value;
  if (!pnh.getParam(key, value) || value.empty()) {
    throw std::runtime_error("parameter " + pnh.resolveName(key) + " (a path) is required");
  }
  return value;
}

int run(ros::NodeHandle& nh, ros::NodeHandle& pnh) {
  const std::string sequence_file = kt_bringup::resolvePath(requiredString(pnh, "sequence_file"));
  const std::string output_file = kt_bringup::resolvePath(requiredString(pnh, "output_file"));
  // Steps above the simulator's maximum would be clamped and never answered: reject them as bad input.
  double max_tension = 10.0;
  if (!pnh.getParam("max_tension", max_tension)) nh.getParam("limb_sim_node/max_tension", max_tension);
  const double hold = pnh.param("hold", 0.0);
  const double startup_timeout = pnh.param("startup_timeout", 30.0);
  const int subscribers = pnh.param("subscribers", 1);
  if (subscribers < 1) throw std::runtime_error("~subscribers must be at least 1 (the simulator)");
  const double step_timeout = pnh.param("step_timeout", 10.0);
  const bool end_launch = pnh.param("end_launch", false);

  const std::vector<TendonStep> steps = kt_bringup::loadTendonSequence(sequence_file, max_tension);
  // Refused before the sequence is played, not after: a device, a FIFO, a symbolic link or the sequence file itself.
  const kt_common::OutputTarget record_target = kt_bringup::tipCsvTarget(output_file, sequence_file);
  if (auto problem = kt_common::outputProblem(record_target)) {
    throw std::runtime_error("~output_file: " + *problem);
  }
  ROS_INFO("tendon_sequence_player: %zu steps from %s", steps.size(), sequence_file.c_str());

  Player player(nh);
  if (!player.waitForSimulator(subscribers, startup_timeout)) {
    ROS_ERROR(
        "tendon_sequence_player: no simulator within %.0f s (fewer than %d subscribers of %s or nothing on %s); "
        "is limb_sim_node running?",
        startup_timeout, subscribers, nh.resolveName("kt/tendon_command").c_str(),
        nh.resolveName("kt/limb_state").c_str());
    return 1;
  }

  std::vector<TipRecord> records;
  std::cout << kt_bringup::tableHeader() << std::endl;
  for (const TendonStep& step : steps) {
    const std::optional<kt_msgs::LimbState> state = player.play(step, step_timeout);
    if (!ros::ok()) return 1;
    if (!state) {
      const auto& last = player.lastState().tension;
      ROS_ERROR(
          "tendon_sequence_player: no state for step %zu '%s' (line %d) within %.1f s; the last state reported "
          "(%g, %g, %g, %g) N. Did the simulator clamp or reject the tensions?",
          records.size() + 1, step.label.c_str(), step.line, step_timeout, last[0], last[1], last[2], last[3]);
      return 1;
    }
    TipRecord record;
    record.step = static_cast<int>(records.size()) + 1;
    record.command = step;
    record.tip = {state->tip_pose.position.x, state->tip_pose.position.y, state->tip_pose.position.z};
    record.converged = state->converged;
    records.push_back(record);
    std::cout << kt_bringup::tableRow(record) << std::endl;
    if (!state->converged) {
      ROS_WARN("tendon_sequence_player: step %d '%s' did not converge (%s); recorded the last good shape", record.step,
               step.label.c_str(), state->message.c_str());
    }
    if (hold > 0.0) ros::WallDuration(hold).sleep();
  }

  kt_bringup::writeTipCsvFile(record_target, records);
  std::cout << "tendon_sequence_player: wrote " << records.size() << " steps to " << output_file << std::endl;
  // Exiting at once would make a `required` player's normal end a reported death.
  if (end_launch && kt_bringup::endParentLaunch("tendon_sequence_player")) kt_bringup::waitForLaunchShutdown(30.0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "tendon_sequence_player");
  // The handles outlive run(): the last one to go shuts roscpp (and its logging) down.
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    return run(nh, pnh);
  } catch (const std::exception& e) {
    ROS_FATAL("tendon_sequence_player: %s", e.what());
    return 1;
  }
}
