// kt_inverse_node: inverse kinematics of the limb with the Kinematics Transformer (or the FFNN baseline). A thin ROS
// adapter over the kt_inverse runtime: goals in (kt/goal, kt/goal_path), tendon commands out (kt/tendon_command),
// the measured limb state (kt/limb_state) fills the model's state token. The execution logic (steps, tolerance,
// queue) is waypoint_executor.cpp, the parameters inverse_node_parameters.cpp, the markers ik_markers.cpp.
//
// Goal policy:
// - A goal is rejected (logged, nothing published, counted) when it is not finite or farther than
//   max_goal_distance from base_frame's origin (an absurd magnitude never reaches the model), when tf2 has no
//   transform from its frame to base_frame (the lookup waits at most tf_timeout, default 0: the callback never
//   blocks), or before the first limb state. A goal_path is one request: taken whole (up to max_path_poses poses) or
//   rejected whole (more poses, one bad pose, no transform, no limb state yet), which publishes one kt/ik_result
//   REJECTED with the reason. A kt/goal before the first limb state is answered by a kt/ik_result REJECTED too.
// - ReachTip action goals (kt/reach_tip, reach_tip_server.hpp) follow the same policy and run in the same executor
//   as one request each, with their own tolerance, command budget and redundancy objective. A refused one (the
//   reasons above, or a bad option) ends at once with REJECTED. A new action goal, a cancel, a kt/goal or a
//   goal_path that is taken, and ~reset preempt the action goal, running or queued: its waypoint ends now, and its
//   kt/ik_result and action result say PREEMPTED with the numbers so far. Every action goal gets a result.
// - A goal is transformed with the latest transform of its frame (tf2 at ros::Time(0)), not at its stamp: in a
//   moving frame (limb_tip) it means "relative to where that frame is now", and a lookup at a stamp newer than the
//   frame's last tf message would fail for extrapolation. The stamp only identifies the goal's commands.
// - When idle, a goal runs the model at once in its callback, from the latest measured state: that is the latency
//   path. Otherwise it waits in a bounded queue of goal_queue_size requests (a goal, or a whole goal_path) in which
//   the newest win: a request into a full queue drops the oldest queued one whole (its waypoints counted as
//   dropped). A stream of goals describes where the tip should be now, so stale goals are the ones to lose; the
//   bound keeps a flood from growing memory and delay.
// - Accounting: every kt/goal message is received or lost before the callback (counted from the gaps in its
//   publisher's header.seq, sequence_gaps.hpp); every received goal is rejected or becomes a waypoint; every
//   waypoint is commanded, dropped, failed (the model step threw: counted, /diagnostics ERROR until a step
//   succeeds; the model rolled the step back) or cleared by ~reset, or is still queued.
// - Each command carries the stamp of its goal (the receive time for a goal stamped 0), so a command can be
//   matched to its goal (kt_inverse_latency does).
// - With steps_per_waypoint > 1, the next step runs when a limb state stamped later than the command arrives, until
//   the tip is within tolerance of the goal or the steps are used; then the next queued waypoint starts.
// - ~reset (std_srvs/Trigger) clears the model's history and the queue.
// - The limb the model was trained for (its weights file's metadata) is compared with the IK model (~model/) once,
//   at start-up: a difference is a warning naming every parameter and a /diagnostics WARN ("/kt_inverse_node:
//   model limb", one value per parameter); a model that records no limb cannot be checked (said once, status OK).
#include "inverse_node.hpp"

#include "closed_loop_ik.hpp"
#include "ik_markers.hpp"
#include "ik_result.hpp"
#include "inverse_node_parameters.hpp"
#include "inverse_node_reconfigure.hpp"
#include "kt_cosserat_sim/tendon_joint_state.hpp"
#include "live_inverse_model.hpp"
#include "reach_tip_action.hpp"
#include "reach_tip_server.hpp"
#include "sequence_gaps.hpp"
#include "solve_tip_adapter.hpp"
#include "waypoint_executor.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PointStamped.h>
#include <kt_msgs/IkResult.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <boost/make_shared.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace kt_inverse {
namespace inverse_node {
namespace {

// /diagnostics statuses are named "<the node's resolved name>: <what>", so that limbs in namespaces of their own
// (/left/kt_inverse_node, /right/kt_inverse_node) report apart.
constexpr const char* kDiagnosticName = ": inverse kinematics";
constexpr const char* kModelLimbDiagnosticName = ": model limb";
// kt/goal's subscriber queue: a second of a 1 kHz goal stream waits there while the model steps in the callback;
// what overflows it is counted as lost (header.seq gaps), and memory stays bounded (~0.1 MB).
constexpr std::uint32_t kGoalSubscriberQueue = 1000;

// Latency goal received -> command published, µs.
struct LatencyStats {
  double last = 0.0, sum = 0.0, max = 0.0;
  long count = 0;
  void add(double us) {
    last = us;
    sum += us;
    max = std::max(max, us);
    ++count;
  }
};

diagnostic_msgs::KeyValue keyValue(const std::string& key, const std::string& value) {
  diagnostic_msgs::KeyValue kv;
  kv.key = key;
  kv.value = value;
  return kv;
}

}  // namespace

class InverseNode::Impl {
 public:
  Impl(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const InverseNodeParameters& params)
      : params_(params),
        executor_(
            makeInverseModel(params, live_, limb_check_, experience_), params.executorOptions(),
            [this] { return closed_loop_ ? closed_loop_->pending() : 0; },
            [this](const Waypoint& waypoint) { startWaypoint(waypoint); }, &nowNs),
        tf_listener_(tf_buffer_) {
    closed_loop_ = live_->closedLoop();
    node_name_ = private_nh.getNamespace();
    // Latched: a command is a set-point, and a limb that connects after it was published (at start-up, the first
    // goal can beat the limb's connection) must still receive it.
    command_pub_ = nh.advertise<kt_msgs::TendonForces>("kt/tendon_command", 10, true);
    // The commands again as the URDF's tendon joints (effort = tension), for the tools that plot joints.
    tendon_names_ = kt_cosserat_sim::limb_sim::tendonNames(kt_cosserat_sim::limb_sim::readTendonJoints(
        nh, params_.base_frame, params_.model.geometry.tendon_angle, "kt_inverse_node"));
    command_joints_pub_ = nh.advertise<sensor_msgs::JointState>("kt/tendon_command_joint_states", 10, true);
    marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("kt/ik_markers", 1, true);
    ik_result_pub_ = nh.advertise<kt_msgs::IkResult>("kt/ik_result", 100);
    diagnostics_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
    // Deep subscriber queues: the callbacks are short, and a goal the transport dropped could not be counted.
    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    goal_sub_ = nh.subscribe("kt/goal", kGoalSubscriberQueue, &Impl::onGoal, this, hints);
    path_sub_ = nh.subscribe("kt/goal_path", 10, &Impl::onPath, this, hints);
    state_sub_ = nh.subscribe("kt/limb_state", 100, &Impl::onState, this, hints);
    reset_srv_ = private_nh.advertiseService("reset", &Impl::onReset, this);
    reach_tip_ = std::make_unique<ReachTipServer>(
        nh, "kt/reach_tip", [this](const kt_msgs::ReachTipGoal& goal, std::uint64_t r) { onReachTip(goal, r); },
        [this](std::uint64_t r, const std::string& why) { preempt(r, why); });
    tip_solver_ = makeTipSolver(params_);
    if (!experience_.maneuvers.empty()) {
      if (auto problem = tip_solver_->setExperience(experience_.maneuvers))
        ROS_WARN("kt_inverse_node: kt/solve_tip starts without the maneuver experience: %s", problem->c_str());
      experience_.maneuvers = {};  // the planners hold their own
    }
    solve_tip_srv_ = nh.advertiseService("kt/solve_tip", &Impl::onSolveTip, this);
    diagnostics_timer_ = nh.createTimer(ros::Duration(1.0), &Impl::onDiagnostics, this);
    marker_timer_ = nh.createTimer(ros::Duration(0.1), &Impl::onMarkerTimer, this);
    ROS_INFO(
        "kt_inverse_node: %s model %s; %d step(s) per waypoint, tolerance %.4g m, tensions in [0, %.4g] N, queue of "
        "%d requests (goals, or paths of up to %d poses); goals on %s and %s, commands on %s",
        variantName(params_.variant).c_str(), params_.modelPath().c_str(), params_.steps_per_waypoint,
        params_.tolerance, params_.max_tension, params_.goal_queue_size, params_.max_path_poses,
        goal_sub_.getTopic().c_str(), path_sub_.getTopic().c_str(), command_pub_.getTopic().c_str());
    if (limb_check_.result == ModelLimbCheck::Result::kSame)
      ROS_INFO("kt_inverse_node: %s", limb_check_.message.c_str());
    else
      ROS_WARN("kt_inverse_node: %s", limb_check_.message.c_str());
    if (!experience_.note.empty()) ROS_INFO("kt_inverse_node: %s", experience_.note.c_str());
    model_limb_status_ = modelLimbStatus();
    reconfigure_ = std::make_unique<InverseNodeReconfigure>(
        private_nh, params_, [this](const InverseNodeParameters& next) { return acceptLiveParameters(next); });
  }

 private:
  // A set of live parameters (dynamic_reconfigure, inverse_node_reconfigure.hpp): the node's values at once
  // (/diagnostics), the model's and the executor's from the next waypoint on (startWaypoint).
  std::optional<std::string> acceptLiveParameters(const InverseNodeParameters& next) {
    try {
      live_->stage(next);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    params_ = next;
    live_staged_ = true;
    return std::nullopt;
  }

  // Before each waypoint's first step.
  void startWaypoint(const Waypoint& waypoint) {
    if (live_staged_) {
      live_staged_ = false;
      executor_.setStepOptions(params_.steps_per_waypoint, params_.tolerance);
      live_->apply();
      closed_loop_ = live_->closedLoop();
      goal_redundancy_set_ = false;  // the model applied has the node's
    }
    applyRedundancy(waypoint);
  }

  // An action goal's own redundancy objective for its waypoint; the node's again for the next waypoint without one.
  void applyRedundancy(const Waypoint& waypoint) {
    const bool own = goal_refiner_ && waypoint.request == goal_refiner_request_;
    if (!closed_loop_ || (!own && !goal_redundancy_set_)) return;
    const RefinerOptions& r = own ? *goal_refiner_ : params_.refiner;
    closed_loop_->setRedundancy(r.redundancy, r.pretension);
    goal_redundancy_set_ = own;
  }

  // A ReachTip goal (numbered `request`): the goal policy of kt/goal, then one request of the executor.
  void onReachTip(const kt_msgs::ReachTipGoal& goal, std::uint64_t request) {
    const auto received = std::chrono::steady_clock::now();
    const std::string& frame = goal.target.header.frame_id;
    const std::int64_t stamp_ns = stampNs(goal.target.header.stamp);
    std::string problem;
    const std::optional<geometry_msgs::TransformStamped> transform = lookup(goal.target.header, problem);
    if (!transform) return rejectPath("reach_tip: " + problem, frame, stamp_ns, request);
    geometry_msgs::Point target;
    tf2::doTransform(goal.target.point, target, *transform);
    if (const std::optional<std::string> bad = targetProblem(target))
      return rejectPath("reach_tip: " + *bad, frame, stamp_ns, request);
    const std::optional<ReachTipOptions> options =
        reachTipOptions(goal, params_.refiner, params_.max_tension, params_.refine, problem);
    if (!options) return rejectPath("reach_tip: " + problem, frame, stamp_ns, request);
    if (!executor_.hasMeasurement())
      return rejectPath("reach_tip: no limb state has arrived yet on kt/limb_state", frame, stamp_ns, request);
    Waypoint waypoint = makeWaypoint(target, goal.target.header.stamp, received);
    waypoint.request = request;
    waypoint.tolerance = options->tolerance;
    waypoint.max_commands = options->max_commands;
    goal_refiner_ = options->refiner;
    goal_refiner_request_ = request;
    if (const std::optional<WaypointExecutor::Result> result = executor_.addWaypoints({waypoint}, nowNs()))
      handle(*result);
  }

  // Ends action goal `request` now (running or queued): kt/ik_result and the action's result PREEMPTED.
  void preempt(std::uint64_t request, const std::string& why) {
    if (request == 0) return;
    ROS_INFO("kt_inverse_node: reach_tip goal %lu %s", static_cast<unsigned long>(request), why.c_str());
    handle(executor_.cancel(request, nowNs()), why);
  }

  void onGoal(const ros::MessageEvent<const geometry_msgs::PointStamped>& event) {
    const auto received = std::chrono::steady_clock::now();
    const geometry_msgs::PointStamped::ConstPtr& msg = event.getMessage();
    ++received_goals_;
    if (const std::uint64_t lost = goal_gaps_.observe(event.getPublisherName(), msg->header.seq)) {
      ROS_WARN_THROTTLE(1.0, "kt_inverse_node: %lu goal(s) from %s lost before the callback (header.seq gap)",
                        static_cast<unsigned long>(lost), event.getPublisherName().c_str());
    }
    const std::string& frame = msg->header.frame_id;
    std::string problem;
    const std::optional<geometry_msgs::TransformStamped> transform = lookup(msg->header, problem);
    if (!transform) return reject(problem, frame);
    geometry_msgs::Point target;
    tf2::doTransform(msg->point, target, *transform);
    if (const std::optional<std::string> bad = targetProblem(target)) return reject(*bad, frame);
    submit({makeWaypoint(target, msg->header.stamp, received)}, frame, stampNs(msg->header.stamp));
  }

  void onPath(const ros::MessageEvent<const nav_msgs::Path>& event) {
    const auto received = std::chrono::steady_clock::now();
    const nav_msgs::Path::ConstPtr& msg = event.getMessage();
    ++received_paths_;
    if (const std::uint64_t lost = path_gaps_.observe(event.getPublisherName(), msg->header.seq)) {
      ROS_WARN_THROTTLE(1.0, "kt_inverse_node: %lu goal_path(s) from %s lost before the callback (header.seq gap)",
                        static_cast<unsigned long>(lost), event.getPublisherName().c_str());
    }
    const std::string& frame = msg->header.frame_id;
    const std::int64_t stamp_ns = stampNs(msg->header.stamp);
    if (msg->poses.empty()) return rejectPath("the goal_path has no poses", frame, stamp_ns);
    // Before any work on the poses: a path too long for one request is refused whole.
    if (const std::optional<std::string> problem = pathProblem(msg->poses.size(), executor_.options().max_path_poses))
      return rejectPath(*problem, frame, stamp_ns);
    std::string problem;
    const std::optional<geometry_msgs::TransformStamped> transform = lookup(msg->header, problem);
    if (!transform) return rejectPath("goal_path: " + problem, frame, stamp_ns);
    std::vector<Waypoint> waypoints;
    waypoints.reserve(msg->poses.size());
    for (std::size_t i = 0; i < msg->poses.size(); ++i) {
      const geometry_msgs::PoseStamped& pose = msg->poses[i];
      geometry_msgs::Point target;
      tf2::doTransform(pose.pose.position, target, *transform);
      if (const std::optional<std::string> bad = targetProblem(target)) {
        return rejectPath("goal_path pose " + std::to_string(i) + ": " + *bad + "; the whole path is rejected", frame,
                          stamp_ns);
      }
      // A pose's own stamp identifies its commands; poses stamped 0 take the path's stamp.
      const ros::Time stamp = pose.header.stamp.isZero() ? msg->header.stamp : pose.header.stamp;
      waypoints.push_back(makeWaypoint(target, stamp, received));
    }
    if (executor_.hasMeasurement()) preempt(reach_tip_->active(), "preempted by a goal_path");
    const std::optional<WaypointExecutor::Result> result = executor_.addWaypoints(std::move(waypoints), nowNs());
    if (!result) return rejectPath("no limb state has arrived yet on kt/limb_state", frame, stamp_ns);
    if (result->refused) return rejectPath(*result->refused, frame, stamp_ns);
    handle(*result);
  }

  void onState(const kt_msgs::LimbState::ConstPtr& msg) {
    const geometry_msgs::Point& p = msg->tip_pose.position;
    Measurement m;
    m.tip = Eigen::Vector3d(p.x, p.y, p.z);
    m.tension = Eigen::Vector4d(msg->tension[0], msg->tension[1], msg->tension[2], msg->tension[3]);
    if (!m.tip.allFinite() || !m.tension.allFinite()) {
      ROS_WARN_THROTTLE(1.0, "kt_inverse_node: ignoring a limb state with a non-finite tip or tension");
      return;
    }
    if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.base_frame) {
      ROS_WARN_THROTTLE(1.0, "kt_inverse_node: ignoring a limb state in frame '%s': it must be in '%s'",
                        msg->header.frame_id.c_str(), params_.base_frame.c_str());
      return;
    }
    // A state stamped 0 (a limb without a clock) counts as measured when it arrives.
    m.stamp_ns =
        static_cast<std::int64_t>((msg->header.stamp.isZero() ? ros::Time::now() : msg->header.stamp).toNSec());
    trail_.push_back(m.tip);
    if (trail_.size() > static_cast<std::size_t>(params_.trail_length)) trail_.pop_front();
    markers_changed_ = true;
    handle(executor_.onMeasurement(m, nowNs()));
  }

  bool onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    preempt(reach_tip_->active(), "cleared by ~reset");
    const std::size_t queued = executor_.queued();
    executor_.reset();
    cleared_ += queued;
    res.success = true;
    res.message = "cleared the model history and " + std::to_string(queued) + " queued goal(s)";
    ROS_INFO("kt_inverse_node: reset: %s", res.message.c_str());
    return true;
  }

  // kt/solve_tip: tensions for a tip on the IK model (solve_tip_service.hpp) under kt/goal's goal policy; nothing is
  // commanded, the node's model, friction state and queue stay as they were. It runs in the callback thread: goals
  // and states wait while it solves (at most its timeout).
  bool onSolveTip(kt_msgs::SolveTip::Request& req, kt_msgs::SolveTip::Response& res) {
    std::string problem;
    const std::optional<geometry_msgs::TransformStamped> transform = lookup(req.target.header, problem);
    geometry_msgs::Point target;
    if (transform) tf2::doTransform(req.target.point, target, *transform);
    const std::optional<std::string> bad = transform ? targetProblem(target) : problem;
    if (bad) {
      res = rejectedTipResponse(*bad);
    } else {
      LimbSnapshot limb;
      limb.measured = executor_.latestMeasurement();
      if (closed_loop_) {
        limb.friction = closed_loop_->frictionState();
        limb.model = closed_loop_->model();
      }
      const Eigen::Vector3d base_target(target.x, target.y, target.z);
      res = tipResponse(tip_solver_->solve(tipQuery(req, base_target, params_.refiner), limb));
    }
    if (!res.message.empty())
      ROS_WARN_THROTTLE(1.0, "kt_inverse_node: solve_tip (frame '%s'): %s", req.target.header.frame_id.c_str(),
                        res.message.c_str());
    return true;
  }

  // The latest transform from the goal's frame to base_frame (see the goal policy), waiting at most tf_timeout for
  // one to exist; base_frame itself needs no lookup.
  std::optional<geometry_msgs::TransformStamped> lookup(const std_msgs::Header& header, std::string& problem) {
    if (header.frame_id.empty()) {
      problem = "the goal has no frame_id (use " + params_.base_frame + ")";
      return std::nullopt;
    }
    if (header.frame_id == params_.base_frame) {
      geometry_msgs::TransformStamped identity;
      identity.transform.rotation.w = 1.0;
      return identity;
    }
    try {
      return tf_buffer_.lookupTransform(params_.base_frame, header.frame_id, ros::Time(0),
                                        ros::Duration(params_.tf_timeout));
    } catch (const tf2::TransformException& e) {
      problem = "no transform to " + params_.base_frame + ": " + e.what();
      return std::nullopt;
    }
  }

  // Why the goal `target` (base frame) is refused, in words that name the frame; nothing when it is acceptable.
  std::optional<std::string> targetProblem(const geometry_msgs::Point& target) const {
    const std::optional<std::string> problem =
        inverse_node::goalProblem(Eigen::Vector3d(target.x, target.y, target.z), params_.max_goal_distance);
    if (!problem) return std::nullopt;
    return "in " + params_.base_frame + ", " + *problem;
  }

  // A stamp in ns; a message stamped 0 takes the time it arrives.
  static std::int64_t stampNs(const ros::Time& stamp) {
    return static_cast<std::int64_t>((stamp.isZero() ? ros::Time::now() : stamp).toNSec());
  }

  Waypoint makeWaypoint(const geometry_msgs::Point& target, const ros::Time& stamp,
                        std::chrono::steady_clock::time_point received) const {
    Waypoint w;
    w.target = Eigen::Vector3d(target.x, target.y, target.z);
    w.stamp_ns = stampNs(stamp);
    w.received = received;
    return w;
  }

  // A kt/goal taken (it preempts a ReachTip goal); before the first limb state it is answered REJECTED.
  void submit(std::vector<Waypoint> waypoints, const std::string& frame, std::int64_t stamp_ns) {
    if (executor_.hasMeasurement()) preempt(reach_tip_->active(), "preempted by a goal on kt/goal");
    const std::optional<WaypointExecutor::Result> result = executor_.addWaypoints(std::move(waypoints), nowNs());
    if (!result) return rejectPath("no limb state has arrived yet on kt/limb_state", frame, stamp_ns);
    handle(*result);
  }

  // `preempted`: why result.cancelled was cancelled.
  void handle(const WaypointExecutor::Result& result, const std::string& preempted = {}) {
    if (result.progress) publishFeedback(*result.progress);
    if (result.cancelled) {
      publishResult(*result.cancelled, result.cancelled_steps, std::nullopt, std::nullopt, preempted);
    }
    if (result.dropped > 0) {
      dropped_ += result.dropped;
      ROS_WARN_THROTTLE(1.0, "kt_inverse_node: goal queue full (%d): dropped the oldest goal(s), %lu so far",
                        params_.goal_queue_size, dropped_);
    }
    if (result.error) {
      ++model_failures_;
      last_model_failure_ = *result.error;
      model_failing_ = true;
      ROS_ERROR_THROTTLE(1.0,
                         "kt_inverse_node: the model step failed (%s); the waypoint is abandoned (%lu failures so "
                         "far)",
                         result.error->c_str(), model_failures_);
    }
    if (result.finished_error) tracking_error_ = result.finished_error;
    // Before a command of the next waypoint replaces commanded_.
    if (result.ended) publishResult(*result.ended, result.ended_steps, result.finished_tip, result.error, {});
    if (result.command) {
      model_failing_ = false;
      publish(*result.command);
    }
  }

  // kt/ik_result (and an action goal's result) for a waypoint that ended after `steps` commands, and what
  // /diagnostics says about it. `tip`: the tip the executor judged it by (averaged over average_samples states),
  // else the latest state's; `preempted`: why it was cancelled, empty when it was not.
  void publishResult(const Waypoint& waypoint, int steps, const std::optional<Eigen::Vector3d>& tip,
                     const std::optional<std::string>& failure, const std::string& preempted) {
    WaypointOutcome outcome;
    outcome.waypoint = waypoint;
    outcome.steps = steps;
    outcome.tension = commanded_tension_;
    if (steps > 0) outcome.model = commanded_;
    outcome.measured_tip = trail_.empty() ? Eigen::Vector3d::Constant(std::nan("")) : trail_.back();
    if (tip) outcome.measured_tip = *tip;
    outcome.failure = failure;
    if (!preempted.empty()) outcome.preempted = preempted;
    last_result_ = makeIkResult(outcome, executor_.toleranceOf(waypoint), params_.base_frame);
    ik_result_pub_.publish(*last_result_);
    reach_tip_->finish(waypoint.request, *last_result_);
  }

  void publishFeedback(const WaypointExecutor::Progress& progress) {
    kt_msgs::ReachTipFeedback feedback;
    feedback.measured_tip.x = progress.tip.x();
    feedback.measured_tip.y = progress.tip.y();
    feedback.measured_tip.z = progress.tip.z();
    feedback.error = (progress.tip - progress.waypoint.target).norm();
    feedback.commands = progress.commands;
    reach_tip_->feedback(progress.waypoint.request, feedback);
  }

  void publish(const Command& command) {
    commanded_tension_ = command.tension;
    commanded_ = closed_loop_ ? closed_loop_->last() : std::nullopt;
    // The nearest reachable tip of an unreachable goal, for the markers.
    nearest_ =
        commanded_ && !commanded_->reachable ? std::optional<Eigen::Vector3d>(commanded_->model_tip) : std::nullopt;
    // A shared pointer: a subscriber in the same nodelet manager (the limb) gets it without a copy.
    const kt_msgs::TendonForces::Ptr msg = boost::make_shared<kt_msgs::TendonForces>();
    msg->header.stamp.fromNSec(static_cast<uint64_t>(command.waypoint.stamp_ns));
    msg->header.frame_id = params_.base_frame;
    for (int i = 0; i < 4; ++i) msg->tension[i] = command.tension(i);
    command_pub_.publish(msg);
    if (command.step == 1) {
      const auto elapsed = std::chrono::steady_clock::now() - command.waypoint.received;
      latency_.add(std::chrono::duration<double, std::micro>(elapsed).count());
    }
    command_joints_pub_.publish(
        kt_cosserat_sim::limb_sim::toJointState(tendon_names_, command.tension, msg->header.stamp));
    goal_ = command.waypoint.target;
    markers_changed_ = true;
  }

  void reject(const std::string& problem, const std::string& frame) {
    ++rejected_;
    last_rejection_ = "frame '" + frame + "': " + problem;
    ROS_WARN_THROTTLE(1.0, "kt_inverse_node: rejected goal in frame '%s': %s (%lu rejected so far)", frame.c_str(),
                      problem.c_str(), rejected_);
  }

  // A goal_path refused whole, a kt/goal before the first limb state or a refused action goal (`request`, else 0):
  // counted and logged as a rejected goal, and answered by one kt/ik_result REJECTED (and the action's result).
  void rejectPath(const std::string& problem, const std::string& frame, std::int64_t stamp_ns,
                  std::uint64_t request = 0) {
    reject(problem, frame);
    const kt_msgs::IkResult result = makeRejectedResult(problem, stamp_ns, params_.base_frame);
    ik_result_pub_.publish(result);
    reach_tip_->finish(request, result);
  }

  // The /diagnostics status of the start-up limb check (it does not change while the node runs).
  diagnostic_msgs::DiagnosticStatus modelLimbStatus() const {
    diagnostic_msgs::DiagnosticStatus status;
    status.name = node_name_ + kModelLimbDiagnosticName;
    status.hardware_id = params_.base_frame;
    const bool different = limb_check_.result == ModelLimbCheck::Result::kDifferent;
    status.level = different ? diagnostic_msgs::DiagnosticStatus::WARN : diagnostic_msgs::DiagnosticStatus::OK;
    status.message = limb_check_.message.substr(0, limb_check_.message.find('\n'));
    status.values.push_back(keyValue("model_file", params_.modelPath()));
    for (const auto& d : limb_check_.differences)
      status.values.push_back(keyValue(d.key, d.describe("model", "IK model")));
    return status;
  }

  void onDiagnostics(const ros::TimerEvent&) {
    diagnostic_msgs::DiagnosticStatus status;
    status.name = node_name_ + kDiagnosticName;
    status.hardware_id = params_.base_frame;
    // What happened since the last report: every rejection, model failure and lost goal shows in one report.
    const unsigned long lost = goal_gaps_.lost() + path_gaps_.lost();
    const unsigned long new_rejected = rejected_ - reported_rejected_,
                        new_failures = model_failures_ - reported_failures_, new_lost = lost - reported_lost_;
    reported_rejected_ = rejected_;
    reported_failures_ = model_failures_;
    reported_lost_ = lost;
    if (model_failing_) {
      status.level = diagnostic_msgs::DiagnosticStatus::ERROR;
      status.message = "the last model step failed: " + last_model_failure_ + " (" + std::to_string(model_failures_) +
                       " failure(s) so far; the waypoint was abandoned)";
    } else if (!executor_.hasMeasurement()) {
      status.level = diagnostic_msgs::DiagnosticStatus::WARN;
      status.message = "no limb state received yet on kt/limb_state";
    } else if (new_rejected + new_failures + new_lost > 0) {
      status.level = diagnostic_msgs::DiagnosticStatus::WARN;
      std::vector<std::string> parts;
      if (new_rejected > 0) {
        parts.push_back(std::to_string(new_rejected) + " goal(s) rejected (last: " + last_rejection_ + ")");
      }
      if (new_failures > 0) {
        parts.push_back(std::to_string(new_failures) + " model step(s) failed (last: " + last_model_failure_ + ")");
      }
      if (new_lost > 0) parts.push_back(std::to_string(new_lost) + " goal message(s) lost before the callback");
      status.message = "since the last report: ";
      for (std::size_t i = 0; i < parts.size(); ++i) status.message += (i > 0 ? "; " : "") + parts[i];
    } else if (last_result_ && last_result_->status != kt_msgs::IkResult::REACHED) {
      status.level = diagnostic_msgs::DiagnosticStatus::WARN;
      status.message = "the last goal: " + last_result_->message;
    } else {
      status.level = diagnostic_msgs::DiagnosticStatus::OK;
      status.message = executor_.busy() ? "executing" : "idle";
    }
    auto number = [](double v) { return std::to_string(v); };
    status.values = {
        keyValue("model_file", params_.modelPath()),
        keyValue("variant", variantName(params_.variant)),
        keyValue("steps_per_waypoint", std::to_string(params_.steps_per_waypoint)),
        keyValue("latency_last_us", number(latency_.last)),
        keyValue("latency_mean_us", number(latency_.count > 0 ? latency_.sum / latency_.count : 0.0)),
        keyValue("latency_max_us", number(latency_.max)),
        keyValue("commanded_waypoints", std::to_string(latency_.count)),
        keyValue("tracking_error_m", tracking_error_ ? number(*tracking_error_) : "none yet"),
        keyValue("received_goals", std::to_string(received_goals_)),
        keyValue("lost_goals", std::to_string(goal_gaps_.lost())),
        keyValue("received_paths", std::to_string(received_paths_)),
        keyValue("lost_paths", std::to_string(path_gaps_.lost())),
        keyValue("rejected_goals", std::to_string(rejected_)),
        keyValue("dropped_goals", std::to_string(dropped_)),
        keyValue("model_failures", std::to_string(model_failures_)),
        keyValue("cleared_goals", std::to_string(cleared_)),
        keyValue("queued_goals", std::to_string(executor_.queued())),
        keyValue("executing", executor_.busy() ? "1" : "0"),
        keyValue("last_rejection", last_rejection_.empty() ? "none" : last_rejection_),
        keyValue("last_model_failure", last_model_failure_.empty() ? "none" : last_model_failure_),
        keyValue("refine", params_.refine ? redundancyName(params_.refiner) : "off"),
        keyValue("tolerance", number(params_.tolerance)),
        keyValue("feedback_gain", number(params_.feedback.gain)),
        keyValue("feedback_max_step", number(params_.feedback.max_step)),
        keyValue("last_reconfigure", reconfigure_->last()),
        keyValue("model_limb", modelLimbSummary()),
        keyValue("last_goal_result",
                 last_result_ ? (last_result_->message.empty() ? "reached" : last_result_->message) : "none yet"),
    };
    diagnostic_msgs::DiagnosticArray array;
    array.header.stamp = ros::Time::now();
    array.status.push_back(status);
    array.status.push_back(model_limb_status_);
    diagnostics_pub_.publish(array);
  }

  std::string modelLimbSummary() const {
    switch (limb_check_.result) {
      case ModelLimbCheck::Result::kSame: return "the IK model's";
      case ModelLimbCheck::Result::kDifferent: break;
      case ModelLimbCheck::Result::kUnknown: return "not recorded or unreadable: not checked";
    }
    std::string keys;
    for (const auto& d : limb_check_.differences) keys += (keys.empty() ? "" : ", ") + d.key;
    return "differs from the IK model's: " + keys;
  }

  // Markers at most at 10 Hz: a flood of states or goals must not flood rviz.
  void onMarkerTimer(const ros::TimerEvent&) {
    if (!markers_changed_) return;
    markers_changed_ = false;
    std_msgs::Header header;  // stamp 0: rviz draws with the latest transform
    header.frame_id = params_.base_frame;
    visualization_msgs::MarkerArray markers = makeIkMarkers(goal_, trail_, header, nearest_);
    if (!nearest_ && nearest_shown_) markers.markers.push_back(deleteNearestMarker(header));
    nearest_shown_ = nearest_.has_value();
    marker_pub_.publish(markers);
  }

  static std::int64_t nowNs() { return static_cast<std::int64_t>(ros::Time::now().toNSec()); }

  InverseNodeParameters params_;
  LiveInverseModel* live_ = nullptr;     // inside executor_ (set by its initialiser)
  ClosedLoopIk* closed_loop_ = nullptr;  // live_'s when ~refine is on
  bool live_staged_ = false;             // live parameters wait for the next waypoint
  ModelLimbCheck limb_check_;            // set by executor_'s initialiser
  LearnedExperience experience_;         // the planners' start (~maneuver_experience), set there too
  WaypointExecutor executor_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Publisher command_pub_, marker_pub_, diagnostics_pub_, ik_result_pub_;
  ros::Publisher command_joints_pub_;        // kt/tendon_command_joint_states
  std::array<std::string, 4> tendon_names_;  // their JointState names (the URDF's tendon joints)
  ros::Subscriber goal_sub_, path_sub_, state_sub_;
  ros::ServiceServer reset_srv_;
  std::unique_ptr<TipSolver> tip_solver_;  // kt/solve_tip's own learned model and planner
  ros::ServiceServer solve_tip_srv_;
  std::unique_ptr<ReachTipServer> reach_tip_;
  std::optional<RefinerOptions> goal_refiner_;  // the redundancy objective of action goal goal_refiner_request_
  std::uint64_t goal_refiner_request_ = 0;
  bool goal_redundancy_set_ = false;  // the model has an action goal's redundancy objective, not the node's
  ros::Timer diagnostics_timer_, marker_timer_;
  diagnostic_msgs::DiagnosticStatus model_limb_status_;
  std::unique_ptr<InverseNodeReconfigure> reconfigure_;  // the live parameters' server
  std::string node_name_;  // resolved (a nodelet's own name), the prefix of the diagnostics' names

  LatencyStats latency_;
  std::optional<double> tracking_error_;
  unsigned long received_goals_ = 0, received_paths_ = 0, rejected_ = 0, dropped_ = 0, model_failures_ = 0,
                cleared_ = 0;
  SequenceGaps goal_gaps_, path_gaps_;
  std::string last_rejection_, last_model_failure_;
  bool model_failing_ = false;  // the last model step failed and none has succeeded since
  unsigned long reported_rejected_ = 0, reported_failures_ = 0, reported_lost_ = 0;  // at the last diagnostics
  std::optional<Eigen::Vector3d> goal_;
  std::optional<Eigen::Vector3d> nearest_;  // the nearest reachable tip of an unreachable goal
  bool nearest_shown_ = false;
  Eigen::Vector4d commanded_tension_ = Eigen::Vector4d::Zero();  // the last command ...
  std::optional<IkStep> commanded_;                              // ... and the IK model's side of it
  std::optional<kt_msgs::IkResult> last_result_;
  std::deque<Eigen::Vector3d> trail_;
  bool markers_changed_ = false;
};

InverseNode::InverseNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const InverseNodeParameters& params)
    : impl_(std::make_unique<Impl>(nh, private_nh, params)) {}

InverseNode::~InverseNode() = default;

}  // namespace inverse_node
}  // namespace kt_inverse
