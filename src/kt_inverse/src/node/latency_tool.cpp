// kt_inverse_latency: measures goal -> command latency of a running kt_inverse_node (latency_probe.hpp) from its own
// process, so goals and commands each cross a roscpp TCP connection. Prints count, mean, median, p99 and max of
// (receive time - goal stamp), µs. Inside a nodelet manager, the nodelet kt_inverse/LatencyNodelet measures the same
// without TCP.
//   rosrun kt_inverse kt_inverse_latency _count:=1000 _rate:=50
#include "latency_probe.hpp"

#include <ros/ros.h>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  ros::init(argc, argv, "kt_inverse_latency");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  kt_inverse::latency::LatencyRun run;
  run.count = private_nh.param("count", run.count);
  run.rate = private_nh.param("rate", run.rate);
  run.frame = private_nh.param("frame", run.frame);
  if (const std::string problem = kt_inverse::latency::runProblem(run); !problem.empty()) {
    ROS_FATAL("kt_inverse_latency: %s", problem.c_str());
    return 1;
  }
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const kt_inverse::latency::LatencyReport report =
      kt_inverse::latency::measureLatency(nh, run, [] { return ros::ok(); });
  if (!report.ok) {
    if (!ros::ok()) return 0;
    ROS_FATAL("kt_inverse_latency: %s", report.text.c_str());
    return 1;
  }
  std::printf("%s\n", report.text.c_str());
  return 0;
}
