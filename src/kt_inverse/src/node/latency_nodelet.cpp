// kt_inverse/LatencyNodelet: kt_inverse_latency (latency_probe.hpp) inside the nodelet manager of kt_inverse_node,
// so that goals and commands pass as shared pointers, without TCP: the goal -> command path of the nodelet setup.
// Private parameters count, rate, frame as the tool's; the result line is logged (INFO) and published latched on
// ~summary (std_msgs/String), "failed: <why>" when there is no figure.
//   rosrun nodelet nodelet load kt_inverse/LatencyNodelet kt_nodelet_manager __name:=kt_inverse_latency _count:=1000
//     (with _rate:=50 and the like: the private parameters)
#include "latency_probe.hpp"

#include <nodelet/exception.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <pluginlib/class_list_macros.hpp>

#include <atomic>
#include <string>
#include <thread>

namespace kt_inverse {
namespace latency {

class LatencyNodelet : public nodelet::Nodelet {
 public:
  ~LatencyNodelet() override {
    stop_ = true;
    if (worker_.joinable()) worker_.join();
  }

 private:
  void onInit() override {
    ros::NodeHandle& private_nh = getPrivateNodeHandle();
    LatencyRun run;
    run.count = private_nh.param("count", run.count);
    run.rate = private_nh.param("rate", run.rate);
    run.frame = private_nh.param("frame", run.frame);
    if (const std::string problem = runProblem(run); !problem.empty()) {
      NODELET_FATAL("kt_inverse_latency: %s", problem.c_str());
      throw nodelet::Exception("kt_inverse_latency not started: " + problem);
    }
    summary_pub_ = private_nh.advertise<std_msgs::String>("summary", 1, true);
    // The goals are sent from a thread of the nodelet's own: onInit must return for the manager to serve the
    // commands' callbacks.
    worker_ = std::thread([this, run] {
      const LatencyReport report = measureLatency(getMTNodeHandle(), run, [this] { return !stop_ && ros::ok(); });
      if (stop_ || !ros::ok()) return;
      std_msgs::String summary;
      summary.data = report.ok ? report.text : "failed: " + report.text;
      if (report.ok)
        NODELET_INFO("kt_inverse_latency: %s", report.text.c_str());
      else
        NODELET_ERROR("kt_inverse_latency: %s", report.text.c_str());
      summary_pub_.publish(summary);
    });
  }

  std::atomic<bool> stop_{false};
  ros::Publisher summary_pub_;
  std::thread worker_;
};

}  // namespace latency
}  // namespace kt_inverse

PLUGINLIB_EXPORT_CLASS(kt_inverse::latency::LatencyNodelet, nodelet::Nodelet)
