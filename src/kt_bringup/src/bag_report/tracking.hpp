// Tracking error of the inverse-kinematics loop from its message stream, ROS-free: used live (tracking_report_node)
// and offline on a bag (kt_bag_report).
//
// Pairing: kt_inverse_node stamps every command with its goal's stamp, and may send several commands (model steps)
// per goal; the goal's result is the first limb state received after the goal's last command that reports that
// command's tensions (the simulator republishes its state, so earlier states describe the limb before the command).
#pragma once

#include <array>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "kt_common/output_file.hpp"

namespace kt_bringup {

using Vec3 = std::array<double, 3>;
using Tension4 = std::array<double, 4>;

// `time` is when the message was received (bag time or ros::Time::now()), seconds; `stamp_ns` its header stamp.
struct GoalEvent {
  double time = 0.0;
  std::int64_t stamp_ns = 0;
  std::string frame;
  Vec3 point{};  // m
};

struct CommandEvent {
  double time = 0.0;
  std::int64_t stamp_ns = 0;  // the goal's stamp
  Tension4 tension{};         // N
};

struct StateEvent {
  double time = 0.0;
  std::string frame;
  Tension4 tension{};  // N, as applied
  Vec3 tip{};          // m
  bool converged = false;
};

struct TrackingRow {
  int goal = 0;  // 1-based, in order of arrival
  GoalEvent target;
  int commands = 0;                   // commands sent for the goal
  std::optional<Tension4> tension;    // the last command
  std::optional<StateEvent> reached;  // the limb state after it
  std::string problem;                // why there is no result (empty when there is one); a goal or a tip that is
                                      // not finite is never a result
  double error() const;               // m, |tip - goal|; NaN without a result
};

struct TrackingSummary {
  int goals = 0;
  int reached = 0;
  double mean = 0.0, std = 0.0, max = 0.0;  // m, over the reached goals (population standard deviation)
};

// States are matched to commands when every tension agrees within `tension_tolerance` N.
std::vector<TrackingRow> pairTracking(const std::vector<GoalEvent>& goals, const std::vector<CommandEvent>& commands,
                                      const std::vector<StateEvent>& states, double tension_tolerance = 1e-9);
TrackingSummary summarize(const std::vector<TrackingRow>& rows);

// CSV, one line per goal: goal,stamp_ns,goal_x_m,goal_y_m,goal_z_m,commands,T1_N..T4_N,tip_x_m,tip_y_m,tip_z_m,
// error_mm,converged,problem (empty fields where there is no result); tensions with 17 significant digits.
void writeTrackingCsv(std::ostream& out, const std::vector<TrackingRow>& rows);
// "goals N, reached M, error mean A mm, std B mm, max C mm"
std::string summaryLine(const TrackingSummary& summary);
// Writes the CSV, then the summary as '#' lines after it, with output_file.hpp's rules (refused targets, a
// temporary file renamed on success). Throws std::runtime_error.
void writeTrackingReport(const kt_common::OutputTarget& target, const std::vector<TrackingRow>& rows);
// The live report's file, rewritten at every update: replaced (--force semantics), parent folders created.
void writeTrackingReport(const std::string& path, const std::vector<TrackingRow>& rows);

}  // namespace kt_bringup
