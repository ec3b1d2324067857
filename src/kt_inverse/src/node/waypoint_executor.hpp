// The execution logic of kt_inverse_node without ROS: requests (one goal, or a whole path of waypoints) wait in a
// bounded newest-wins queue (goal_queue.hpp), each waypoint is driven by one or more model steps from the measured
// limb state, and a waypoint ends when the tip is within `tolerance` of it or its steps are used up.
//
// A path is one request: it is queued whole (up to max_path_poses waypoints; a longer one is refused whole, nothing
// queued), runs in order, and a request into a full queue drops the oldest queued request whole, never a part of a
// path. The queue holds at most queue_size requests, so at most queue_size x max_path_poses waypoints.
//
// Timing: a step's command is issued at `now_ns`; a measurement describes the limb after the command only when it
// is stamped later than that and reports the commanded tensions (within command_match_tolerance): a limb that
// republishes its state periodically (limb_sim_node does) may send a later-stamped state of the old shape between
// the command and its answer, and stepping from that one would make the history depend on timing. A limb that
// never reports the commanded tensions (measured ones, or its own clamping) is taken at its word after
// state_timeout. Other measurements update the state but do not end or repeat a step. All stamps are nanoseconds
// on the clock of the measurements (ros::Time in the node).
//
// Noise: a measured tip (motion capture, ~1 mm) must not be chased. With average_samples = N > 1 a command is
// judged, and the next step computed, from the first N states that answer it and are stamped at least
// settle_time after it, averaged by their per-coordinate median (tips and tensions): it divides the noise's
// standard deviation by about sqrt(N / (pi / 2)) and, unlike the mean, ignores a minority of outliers, e.g. a
// tip sampled just before the limb moved paired with tensions sampled just after (measured: 1 in 750 assembled
// states of real_limb.launch, 53 mm off). settle_time waits for a real limb's motion to decay. The filter belongs
// here, not in the sensor path: only the executor knows which states describe the limb after one command; a
// moving average over the stream would mix the shapes before and after it.
//
// A plan of several commands (an approach maneuver of ClosedLoopIk under tendon friction) is sent in order, each
// command answered by a state before the next, as every step is: while `pending` (a function given at construction)
// reports commands of the plan still to send, the waypoint does not end on its step count (it still ends when the tip
// is within tolerance).
//
// A model step that fails (the predictor throws, or returns non-finite tensions against its contract) abandons its
// waypoint and nothing is commanded; the predictor leaves its history as before the failed step, so one bad step
// cannot degrade the goals after it.
#pragma once

#include "goal_queue.hpp"

#include "kt_inverse/tension_predictor.hpp"

#include <Eigen/Core>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace kt_inverse {
namespace inverse_node {

struct Waypoint {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // desired tip, m, in the base frame
  std::int64_t stamp_ns = 0;                         // the goal's stamp, copied into every command of the waypoint
  std::chrono::steady_clock::time_point received;    // when the goal arrived (latency of its first command)
};

struct Measurement {
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();      // measured tip, m, base frame
  Eigen::Vector4d tension = Eigen::Vector4d::Zero();  // measured tendon tensions, N
  std::int64_t stamp_ns = 0;
};

struct Command {
  Eigen::Vector4d tension = Eigen::Vector4d::Zero();  // clamped into [0, max_tension], N
  Waypoint waypoint;                                  // the waypoint this command serves
  int step = 1;                                       // 1 .. steps_per_waypoint
};

struct ExecutorOptions {
  int steps_per_waypoint = 1;             // model steps per waypoint (the paper: 1)
  double tolerance = 0.002;               // m; a waypoint with more steps left ends early once the tip is this close
  double max_tension = 10.0;              // N; commands are clamped into [0, max_tension]
  std::size_t queue_size = 16;            // requests (a goal or a whole path) waiting while one runs
  std::size_t max_path_poses = 10000;     // waypoints of one request; a longer path is refused whole
  double command_match_tolerance = 1e-6;  // N; a state answers the command when its tensions are this close
  double state_timeout = 1.0;             // s; after this, any later-stamped state answers the command
  int average_samples = 1;                // states answering a command whose median is judged (at most 1000)
  double settle_time = 0.0;               // s after a command before the states that answer it are counted
};

/// The largest max_path_poses the executor takes (its queue then holds up to queue_size x this many waypoints).
constexpr std::size_t kMaxPathPosesLimit = 1000000;

/// Why a path of `poses` waypoints cannot be one request: more than `max_poses`; nothing when it can.
std::optional<std::string> pathProblem(std::size_t poses, std::size_t max_poses);

/// Why `target` (m, base frame) cannot be a waypoint: a coordinate that is not finite, or a distance from the base
/// frame's origin above `max_distance` (m; absurd magnitudes, far outside anything the model was trained on, are
/// refused before they reach it); nothing when it can.
std::optional<std::string> goalProblem(const Eigen::Vector3d& target, double max_distance);

class WaypointExecutor {
 public:
  /// Commands of the predictor's current plan still to be sent (ClosedLoopIk::pending).
  using PendingCommands = std::function<int()>;

  /// Throws std::invalid_argument for a null predictor or options out of range. `pending` (may be empty: none ever)
  /// is asked after each answered command.
  WaypointExecutor(std::unique_ptr<TensionPredictor> predictor, const ExecutorOptions& options,
                   PendingCommands pending = {});

  /// What a call produced: a command to publish, a finished waypoint's tracking error, a model error (the
  /// waypoint was abandoned), how many queued waypoints were dropped to make room (a whole request), a request
  /// refused whole.
  struct Result {
    std::optional<Command> command;
    std::optional<double> finished_error;         // |measured tip - target| of the waypoint that just ended, m
    std::optional<Eigen::Vector3d> finished_tip;  // that measured tip (the mean of average_samples states), m
    std::optional<std::string> error;
    std::size_t dropped = 0;
    std::optional<std::string> refused;  // addWaypoints: why the request was refused (pathProblem); nothing queued
    std::optional<Waypoint> ended;       // the waypoint that finished (finished_error) or was abandoned (error)
    int ended_steps = 0;                 // the commands it got
  };

  /// Queues the waypoints, in order, as one request (a full queue drops its oldest request); a request of more than
  /// max_path_poses waypoints is refused whole (Result::refused). When idle, the first waypoint is stepped at once
  /// from the latest measurement. Returns std::nullopt, queueing nothing, before the first measurement.
  std::optional<Result> addWaypoints(std::vector<Waypoint> waypoints, std::int64_t now_ns);

  /// A new measured state; may end the current waypoint, repeat its step, or start the next queued one.
  Result onMeasurement(const Measurement& m, std::int64_t now_ns);

  /// Clears the model's history, the queue and the current request; the latest measurement is kept.
  void reset();

  bool hasMeasurement() const { return latest_.has_value(); }
  bool busy() const { return active_.has_value(); }
  /// Waypoints waiting: the rest of the current request and every queued one.
  std::size_t queued() const { return queued_; }
  const ExecutorOptions& options() const { return options_; }

 private:
  // Steps the active waypoint from the latest measurement; abandons it (result.error) when the model fails.
  void step(std::int64_t now_ns, Result& result);
  void startNext(std::int64_t now_ns, Result& result);
  // The median of one coordinate (a function of a Measurement) over answers_ (not empty).
  template <typename Coordinate>
  double median(Coordinate coordinate);

  std::unique_ptr<TensionPredictor> predictor_;
  ExecutorOptions options_;
  PendingCommands pending_;
  GoalQueue<std::vector<Waypoint>> queue_;  // requests
  std::deque<Waypoint> current_;            // the current request's waypoints after active_
  std::size_t queued_ = 0;                  // waypoints in current_ and queue_
  std::optional<Measurement> latest_;
  std::optional<Waypoint> active_;
  int steps_done_ = 0;
  std::int64_t command_ns_ = 0;                                // when the active waypoint's last command was issued
  Eigen::Vector4d command_tension_ = Eigen::Vector4d::Zero();  // what it commanded
  // The states that answered the last command so far (at most average_samples; reserved at construction).
  std::vector<Measurement> answers_;
  std::vector<double> scratch_;  // one coordinate of the answers, for its median
};

}  // namespace inverse_node
}  // namespace kt_inverse
