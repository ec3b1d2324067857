// kt_inverse_latency: measures goal -> command latency of a running kt_inverse_node (with a limb publishing
// kt/limb_state). Publishes ~count goals on kt/goal at ~rate Hz, each stamped with the time it is sent, cycling
// through reachable tips; the node copies a goal's stamp into its command, so a command on kt/tendon_command is
// matched to its goal by header.stamp. Prints count, mean, median, p99 and max of (receive time - goal stamp), µs.
//   rosrun kt_inverse kt_inverse_latency _count:=1000 _rate:=50
#include <geometry_msgs/PointStamped.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <set>
#include <vector>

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
    geometry_msgs::PointStamped goal;
    goal.header.frame_id = frame;
    goal.point.x = kGoals[i % 3][0];
    goal.point.y = kGoals[i % 3][1];
    goal.point.z = kGoals[i % 3][2];
    std::lock_guard<std::mutex> lock(mutex_);
    goal.header.stamp = ros::Time::now();
    pending_.insert(goal.header.stamp);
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

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "kt_inverse_latency");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  const int count = private_nh.param("count", 500);
  const double rate = private_nh.param("rate", 50.0);
  const std::string frame = private_nh.param<std::string>("frame", "limb_base");
  if (count < 1 || !(rate > 0.0)) {
    ROS_FATAL("kt_inverse_latency: ~count must be at least 1 and ~rate positive");
    return 1;
  }
  ros::AsyncSpinner spinner(1);
  spinner.start();
  LatencyProbe probe(nh);
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(30.0);
  while (ros::ok() && !probe.connected()) {
    if (ros::WallTime::now() > deadline) {
      ROS_FATAL("kt_inverse_latency: no kt_inverse_node on kt/goal and kt/tendon_command after 30 s");
      return 1;
    }
    ros::WallDuration(0.05).sleep();
  }
  ros::WallDuration(0.5).sleep();  // let both connections settle before the first goal
  ros::WallRate loop(rate);
  for (int i = 0; i < count && ros::ok(); ++i) {
    probe.send(i, frame);
    loop.sleep();
  }
  ros::WallDuration(1.0).sleep();  // the last commands
  std::vector<double> us = probe.latencies();
  if (us.empty()) {
    std::printf("sent %d goals, received no matching command\n", count);
    return 1;
  }
  std::sort(us.begin(), us.end());
  double sum = 0.0;
  for (double v : us) sum += v;
  auto quantile = [&](double q) {
    return us[std::min(us.size() - 1, static_cast<std::size_t>(std::ceil(q * us.size())) - 1)];
  };
  std::printf(
      "sent %d, matched %zu; latency goal stamp -> command received, us: mean %.1f, median %.1f, p99 %.1f, "
      "max %.1f\n",
      count, us.size(), sum / us.size(), quantile(0.5), quantile(0.99), us.back());
  return 0;
}
