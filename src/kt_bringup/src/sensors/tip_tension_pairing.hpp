// The pairing of limb_state_assembler: message_filters' ApproximateTime over checked tips (PoseStamped, the tip in
// the base frame) and checked tensions (kt_msgs/TendonForces, whatever the source message was). It picks, among
// the queued messages, the pair whose stamps are closest, each message used at most once, and never pairs stamps
// more than max_interval apart. Fed by hand (add*), after LimbStateAssembler's checks, so that only messages in
// stamp order reach it. Message types only: no master needed (ros::Time must be initialised).
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <kt_msgs/TendonForces.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/synchronizer.h>

#include <functional>

namespace kt_bringup {
namespace sensors {

class TipTensionPairing {
 public:
  using Callback = std::function<void(const geometry_msgs::PoseStamped&, const kt_msgs::TendonForces&)>;

  TipTensionPairing(int queue_size, double max_interval, Callback callback)
      : sync_(Policy(static_cast<std::uint32_t>(queue_size))), callback_(std::move(callback)) {
    sync_.getPolicy()->setMaxIntervalDuration(ros::Duration(max_interval));
    sync_.registerCallback(
        boost::bind(&TipTensionPairing::onPair, this, boost::placeholders::_1, boost::placeholders::_2));
  }

  void addTip(const geometry_msgs::PoseStamped::ConstPtr& tip) { sync_.add<0>(tip); }
  void addTensions(const kt_msgs::TendonForces::ConstPtr& tensions) { sync_.add<1>(tensions); }

 private:
  using Policy = message_filters::sync_policies::ApproximateTime<geometry_msgs::PoseStamped, kt_msgs::TendonForces>;

  void onPair(const geometry_msgs::PoseStamped::ConstPtr& tip, const kt_msgs::TendonForces::ConstPtr& tensions) {
    callback_(*tip, *tensions);
  }

  message_filters::Synchronizer<Policy> sync_;
  Callback callback_;
};

}  // namespace sensors
}  // namespace kt_bringup
