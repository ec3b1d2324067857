#include "latency_probe.hpp"

#include <geometry_msgs/PointStamped.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>

#include <boost/make_shared.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <set>
#include <vector>

#include "kt_common/quantile.hpp"

namespace kt_inverse {
namespace latency {
namespace {

// Tips the simulated limb reaches (kt_forward of "3 9 1 4", "6 2 5 1", "1 1 8 3"), m in limb_base.
constexpr double kGoals[][3] = {
    {0.212509, 0.070823, 0.177035}, {0.540994, 0.123904, 0.123913}, {0.197081, -0.181597, -0.051888}};

class LatencyProbe {
 public:
  explicit LatencyProbe(ros::NodeHandle& nh) {
    goal_pub_ = nh.advertise<geometry_msgs::PointStamped>("kt/goal", 100);
    command_sub_ =
        nh.subscribe("kt/tendon_command", 1000, &LatencyProbe::onCommand, this, ros::TransportHints().tcpNoDelay());
  }

  bool connected() const { return goal_pub_.getNumSubscribers() > 0 && command_sub_.getNumPublishers() > 0; }

  void send(int i, const std::string& frame) {
    const geometry_msgs::PointStamped::Ptr goal = boost::make_shared<geometry_msgs::PointStamped>();
    goal->header.frame_id = frame;
    goal->point.x = kGoals[i % 3][0];
    goal->point.y = kGoals[i % 3][1];
    goal->point.z = kGoals[i % 3][2];
    std::lock_guard<std::mutex> lock(mutex_);
    goal->header.stamp = ros::Time::now();
    pending_.insert(goal->header.stamp);
    goal_pub_.publish(goal);
  }

  std::vector<double> latencies() {
    std::lock_guard<std::mutex> lock(mutex_);
    return latencies_us_;
  }

 private:
  void onCommand(const kt_msgs::TendonForces::ConstPtr& msg) {
    const ros::Time now = ros::Time::now();
    std::lock_guard<std::mutex> lock(mutex_);
    // Only the first command of each of our goals counts (steps_per_waypoint > 1 sends more).
    if (pending_.erase(msg->header.stamp) == 1) latencies_us_.push_back((now - msg->header.stamp).toSec() * 1e6);
  }

  ros::Publisher goal_pub_;
  ros::Subscriber command_sub_;
  std::mutex mutex_;
  std::set<ros::Time> pending_;
  std::vector<double> latencies_us_;
};

// Sleeps `seconds`, in steps short enough to stop soon after keep_going() turns false; false then.
bool sleepFor(double seconds, const std::function<bool()>& keep_going) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::WallTime::now() < end) {
    if (!keep_going()) return false;
    ros::WallDuration(std::min(0.05, (end - ros::WallTime::now()).toSec())).sleep();
  }
  return keep_going();
}

}  // namespace

std::string runProblem(const LatencyRun& run) {
  if (run.count < 1 || !(run.rate > 0.0) || !std::isfinite(run.rate))
    return "~count must be at least 1 and ~rate positive";
  return "";
}

LatencyReport measureLatency(ros::NodeHandle& nh, const LatencyRun& run, const std::function<bool()>& keep_going) {
  LatencyReport report;
  if (!(report.text = runProblem(run)).empty()) return report;
  LatencyProbe probe(nh);
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(30.0);
  while (!probe.connected()) {
    if (!keep_going()) return {false, "stopped before a kt_inverse_node connected"};
    if (ros::WallTime::now() > deadline)
      return {false, "no kt_inverse_node on kt/goal and kt/tendon_command after 30 s"};
    ros::WallDuration(0.05).sleep();
  }
  if (!sleepFor(0.5, keep_going)) return {false, "stopped"};  // let both connections settle before the first goal
  ros::WallRate loop(run.rate);
  int sent = 0;
  for (; sent < run.count && keep_going(); ++sent) {
    probe.send(sent, run.frame);
    loop.sleep();
  }
  sleepFor(1.0, keep_going);  // the last commands
  std::vector<double> us = probe.latencies();
  char line[256];
  if (us.empty()) {
    std::snprintf(line, sizeof line, "sent %d goals, received no matching command", sent);
    return {false, line};
  }
  double sum = 0.0;
  for (double v : us) sum += v;
  const auto quantile = [&](double q) { return kt_common::quantile(us, q); };
  std::snprintf(line, sizeof line,
                "sent %d, matched %zu; latency goal stamp -> command received, us: mean %.1f, median %.1f, p99 %.1f, "
                "max %.1f",
                sent, us.size(), sum / us.size(), quantile(0.5), quantile(0.99),
                *std::max_element(us.begin(), us.end()));
  return {true, line};
}

}  // namespace latency
}  // namespace kt_inverse
