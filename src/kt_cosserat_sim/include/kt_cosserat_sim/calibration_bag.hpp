// kt_calibrate's bag input: the tension and tip time series of a recording (rosbag), for pairQuasiStatic.
#pragma once

#include "kt_cosserat_sim/calibration_samples.hpp"

#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace calibration {

struct BagSeries {
  std::vector<TimedTensions> tensions;
  std::vector<TimedTip> tips;
  std::string tip_frame;  // header.frame_id of the tip messages (all the same)
};

// Reads `tension_topic` (kt_msgs/TendonForces, e.g. /kt/tendon_command, or sensor_msgs/JointState with effort for
// the joints named tendon1..tendon4, e.g. /kt/tendon_states) and `tip_topic` (geometry_msgs/PoseStamped, e.g.
// /kt/mocap/tip or /kt/tip_pose, or kt_msgs/LimbState, e.g. /kt/limb_state: its tip_pose). Times are the bag's
// record times, one clock for both topics. Throws SampleError: not a readable bag, a topic missing or of another
// type, a JointState without one of the tendons' efforts, tips in more than one frame, a crafted bag (its records
// and each message are checked against the bounds of kt_cosserat_sim/bag_file_check.hpp and bag_messages.hpp before
// anything is allocated; the error names the record, or the topic, message and field).
BagSeries readCalibrationBag(const std::string& path, const std::string& tension_topic, const std::string& tip_topic);

}  // namespace calibration
}  // namespace kt_cosserat_sim
