// The execution logic of kt_inverse_node without ROS: requests (one goal, or a whole path of waypoints) wait in a
// bounded newest-wins queue (goal_queue.hpp), each waypoint is driven by one or more model steps from the measured
// limb state, and a waypoint ends when the tip is within `tolerance` of it or its steps are used up.
//
// A path is one request: it is queued whole (up to max_path_poses waypoints; a longer one is refused whole, nothing
// queued), runs in order, and a request into a full queue drops the oldest queued request whole, never a part of a
// path. The queue holds at most queue_size requests, so at most queue_size x max_path_poses waypoints.
//
// Timing: a step's command is issued once the predictor has answered, at the time `clock` (a function given at
// construction) reads then, else at the `now_ns` of the call; a measurement describes the limb after the command only
// when it is stamped later than that and reports the commanded tensions (within command_match_tolerance): a limb that
// republishes its state periodically (limb_sim_node does) may send a later-stamped state of the old shape between
// the command and its answer, and stepping from that one would make the history depend on timing. A limb that
// never reports the commanded tensions (measured ones, or its own clamping) is taken at its word after
// state_timeout. A step may take seconds (under tendon friction a refit of the IK model and a maneuver search): timed
// from before it, a state of the old shape republished meanwhile would be stamped after the command and already
// overdue, and would answer it. Other measurements update the state but do not end or repeat a step. All stamps are
// nanoseconds on the clock of the measurements (ros::Time in the node).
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
// Per waypoint, a request may bring its own tolerance and command budget (Waypoint::tolerance, max_commands; 0: the
// executor's), and `starts` (a function given at construction) is told of every waypoint before its first step, so
// that its owner can set what the predictor does for it (kt_inverse_node: an action goal's redundancy objective).
// cancel() ends a request early: the node's ReachTip goals are cancelled or preempted while they run or wait.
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
  std::uint64_t request = 0;  // the caller's tag of its request, for cancel() (kt_inverse_node: 0 for topic goals)
  double tolerance = 0.0;     // m, this waypoint's tolerance; 0: ExecutorOptions::tolerance
  int max_commands = 0;       // this waypoint's commands; 0: ExecutorOptions::steps_per_waypoint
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
  /// Called with each waypoint before its first step.
  using WaypointStarts = std::function<void(const Waypoint&)>;
  /// Now, in nanoseconds on the clock of the measurements.
  using Clock = std::function<std::int64_t()>;

  /// Throws std::invalid_argument for a null predictor or options out of range. `pending` (may be empty: none ever)
  /// is asked after each answered command; `starts` (may be empty) is called before each waypoint's first step;
  /// `clock` (may be empty: the now_ns of the call) stamps each command after the predictor has answered.
  WaypointExecutor(std::unique_ptr<TensionPredictor> predictor, const ExecutorOptions& options,
                   PendingCommands pending = {}, WaypointStarts starts = {}, Clock clock = {});

  /// The state that answered a command (the median of average_samples states): a waypoint's progress.
  struct Progress {
    Waypoint waypoint;
    Eigen::Vector3d tip = Eigen::Vector3d::Zero();  // m
    int commands = 0;                               // commands sent for the waypoint so far
  };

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
    std::optional<Waypoint> cancelled;   // cancel(): the request's active waypoint, else its first queued one
    int cancelled_steps = 0;             // the commands it got
    std::optional<Progress> progress;    // onMeasurement: a command of the active waypoint was answered
  };

  /// Queues the waypoints, in order, as one request (a full queue drops its oldest request); a request of more than
  /// max_path_poses waypoints is refused whole (Result::refused). When idle, the first waypoint is stepped at once
  /// from the latest measurement. Returns std::nullopt, queueing nothing, before the first measurement.
  std::optional<Result> addWaypoints(std::vector<Waypoint> waypoints, std::int64_t now_ns);

  /// A new measured state; may end the current waypoint, repeat its step, or start the next queued one.
  Result onMeasurement(const Measurement& m, std::int64_t now_ns);

  /// Ends request `request` (Waypoint::request, not 0) now: its active waypoint, else its first queued one, is
  /// Result::cancelled, every other waypoint of it is removed (not counted as dropped), and the next queued request
  /// starts when the active one ended. Nothing happens for a request that is not there.
  Result cancel(std::uint64_t request, std::int64_t now_ns);

  /// Clears the model's history, the queue and the current request; the latest measurement is kept.
  void reset();

  /// steps_per_waypoint and tolerance from now on, also for the active waypoint's next check (kt_inverse_node sets
  /// them from `starts`, before a waypoint's first step); a waypoint's own (Waypoint::max_commands, tolerance) still
  /// win. Throws std::invalid_argument, changing nothing, for values the constructor refuses.
  void setStepOptions(int steps_per_waypoint, double tolerance);

  bool hasMeasurement() const { return latest_.has_value(); }
  const std::optional<Measurement>& latestMeasurement() const { return latest_; }
  bool busy() const { return active_.has_value(); }
  /// Waypoints waiting: the rest of the current request and every queued one.
  std::size_t queued() const { return queued_; }
  const ExecutorOptions& options() const { return options_; }
  /// The tolerance (m) and command budget a waypoint runs with: its own, else the options'.
  double toleranceOf(const Waypoint& w) const { return w.tolerance > 0.0 ? w.tolerance : options_.tolerance; }
  int commandsOf(const Waypoint& w) const { return w.max_commands > 0 ? w.max_commands : options_.steps_per_waypoint; }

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
  WaypointStarts starts_;
  Clock clock_;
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
