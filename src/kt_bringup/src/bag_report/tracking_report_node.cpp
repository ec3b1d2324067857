// tracking_report_node: the tracking error of the live inverse-kinematics loop. Collects kt/goal, kt/tendon_command
// and kt/limb_state, pairs them as kt_bag_report does (bag_report/tracking.hpp) and writes the report (CSV per goal,
// then the summary) to ~output. It ends once the trajectory is over and no command came for ~settle s, or at
// shutdown, writing what it has; exit 1 when ~timeout passes first or no goal was reached. The trajectory is over
// when ~goals goals have a result, or with ~goals 0 when the goals' publishers (waypoint_player) have left.
// With ~end_launch it then ends the roslaunch that started it as Ctrl-C does (SIGINT to its parent, which must be
// roslaunch): roslaunch has no clean way for a node to end a launch, a `required` node's exit ends it with a red
// "REQUIRED process has died" even when the node succeeded.
//
// Parameters (private):
//   ~output      report path (required); folders are created
//   ~goals       goals to wait for, >= 0; 0: until the goals' publishers have left  (default 0)
//   ~settle      s without a new command before the report is final              (default 1)
//   ~timeout     s from start; 0: none                                          (default 0)
//   ~end_launch  end the parent roslaunch once the report is written (not after Ctrl-C)  (default false)
#include "bag_report/tracking.hpp"
#include "end_parent_launch.hpp"

#include <geometry_msgs/PointStamped.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>

#include <mutex>
#include <string>
#include <vector>

namespace {

using namespace kt_bringup;

struct Params {
  std::string output;
  int goals = 0;
  double settle = 1.0;
  double timeout = 0.0;
  bool end_launch = false;
};

// Leaves `value` as it is when the parameter is not set; a parameter of the wrong type is an error, not a default.
template <typename T>
void optional(const ros::NodeHandle& pnh, const std::string& key, T& value) {
  if (pnh.hasParam(key) && !pnh.getParam(key, value)) {
    throw std::runtime_error("parameter " + pnh.resolveName(key) + " has the wrong type");
  }
}

Params loadParams(const ros::NodeHandle& pnh) {
  Params p;
  if (!pnh.getParam("output", p.output) || p.output.empty()) {
    throw std::runtime_error("parameter " + pnh.resolveName("output") + " (the report path) is required");
  }
  optional(pnh, "goals", p.goals);
  optional(pnh, "settle", p.settle);
  optional(pnh, "timeout", p.timeout);
  optional(pnh, "end_launch", p.end_launch);
  if (p.goals < 0) throw std::runtime_error(pnh.resolveName("goals") + " must be >= 0");
  if (!(p.settle >= 0.0) || !(p.timeout >= 0.0)) {
    throw std::runtime_error(pnh.resolveName("settle") + " and " + pnh.resolveName("timeout") + " must be >= 0 s");
  }
  return p;
}

class Collector {
 public:
  explicit Collector(ros::NodeHandle& nh) {
    const auto hints = ros::TransportHints().tcpNoDelay();
    goal_sub_ = nh.subscribe("kt/goal", 1000, &Collector::onGoal, this, hints);
    command_sub_ = nh.subscribe("kt/tendon_command", 1000, &Collector::onCommand, this, hints);
    state_sub_ = nh.subscribe("kt/limb_state", 1000, &Collector::onState, this, hints);
  }

  std::vector<TrackingRow> rows() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return pairTracking(goals_, commands_, states_);
  }

  // True once goals came and nobody publishes them any more.
  bool goalsOver() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return goal_sub_.getNumPublishers() == 0 && !goals_.empty();
  }

  double lastCommandTime() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_.empty() ? 0.0 : commands_.back().time;
  }

 private:
  // Receive times on the node's clock: pairing needs the order of arrival, not the senders' stamps.
  static double now() { return ros::Time::now().toSec(); }

  void onGoal(const geometry_msgs::PointStamped& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    goals_.push_back({now(),
                      static_cast<std::int64_t>(m.header.stamp.toNSec()),
                      m.header.frame_id,
                      {m.point.x, m.point.y, m.point.z}});
  }
  void onCommand(const kt_msgs::TendonForces& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    CommandEvent c{now(), static_cast<std::int64_t>(m.header.stamp.toNSec()), {}};
    std::copy(m.tension.begin(), m.tension.end(), c.tension.begin());
    commands_.push_back(c);
  }
  void onState(const kt_msgs::LimbState& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    StateEvent s{now(),
                 m.header.frame_id,
                 {},
                 {m.tip_pose.position.x, m.tip_pose.position.y, m.tip_pose.position.z},
                 static_cast<bool>(m.converged)};
    std::copy(m.tension.begin(), m.tension.end(), s.tension.begin());
    states_.push_back(s);
  }

  mutable std::mutex mutex_;
  std::vector<GoalEvent> goals_;
  std::vector<CommandEvent> commands_;
  std::vector<StateEvent> states_;
  ros::Subscriber goal_sub_, command_sub_, state_sub_;
};

int run(ros::NodeHandle& nh, ros::NodeHandle& pnh) {
  const Params params = loadParams(pnh);
  Collector collector(nh);
  // One callback thread: the queues' order is the order of arrival.
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const ros::WallTime start = ros::WallTime::now();
  int status = 0;
  double over_since = -1.0;  // s, when the trajectory was first seen over; < 0: not over
  while (ros::ok()) {
    ros::WallDuration(0.1).sleep();
    const double now = ros::Time::now().toSec();
    const bool over = params.goals > 0 ? summarize(collector.rows()).reached >= params.goals : collector.goalsOver();
    if (!over) {
      over_since = -1.0;
    } else {
      if (over_since < 0.0) over_since = now;
      if (now - over_since >= params.settle && now - collector.lastCommandTime() >= params.settle) break;
    }
    if (params.timeout > 0.0 && (ros::WallTime::now() - start).toSec() > params.timeout) {
      const int reached = summarize(collector.rows()).reached;
      if (params.goals > 0) {
        ROS_ERROR("tracking_report_node: only %d of %d goals reached within %.0f s", reached, params.goals,
                  params.timeout);
      } else {
        ROS_ERROR("tracking_report_node: the trajectory did not end within %.0f s (%d goals reached so far)",
                  params.timeout, reached);
      }
      status = 1;
      break;
    }
  }
  // Ctrl-C (or rosnode kill) ends the launch already; only a report that ends by itself ends it here.
  const bool end_launch = params.end_launch && ros::ok();
  spinner.stop();
  const std::vector<TrackingRow> rows = collector.rows();
  writeTrackingReport(params.output, rows);
  const TrackingSummary summary = summarize(rows);
  ROS_INFO("tracking_report_node: %s; wrote %s", summaryLine(summary).c_str(), params.output.c_str());
  if (summary.reached == 0) {
    ROS_ERROR("tracking_report_node: no goal was reached: is kt_inverse_node commanding limb_sim_node?");
    status = 1;
  }
  if (end_launch) endParentLaunch("tracking_report_node");
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "tracking_report_node");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    return run(nh, pnh);
  } catch (const std::exception& e) {
    ROS_FATAL("tracking_report_node: %s", e.what());
    return 1;
  }
}
