// rostest node for demo.test (tendon_demo.launch): waits for the CSV that tendon_sequence_player writes, then checks it
// against the sequence, against the kt/limb_state messages it saw, and against what the hanging limb must do. It
// subscribes ~subscribe_delay s late (default 0), as a recorder may, and checks that it saw every step's command.
#include "tendon_sequence.hpp"

#include <gtest/gtest.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <ros/ros.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <vector>

using namespace kt_bringup;

namespace {

std::mutex mutex;
std::vector<kt_msgs::LimbState> states;
std::vector<kt_msgs::TendonForces> commands;
std::string output_file, sequence_file;

void onState(const kt_msgs::LimbState& s) {
  std::lock_guard<std::mutex> lock(mutex);
  states.push_back(s);
}

void onCommand(const kt_msgs::TendonForces& c) {
  std::lock_guard<std::mutex> lock(mutex);
  commands.push_back(c);
}

bool waitForFile(const std::string& path, double timeout) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < end) {
    if (std::filesystem::exists(path)) return true;
    ros::WallDuration(0.05).sleep();
  }
  return false;
}

const TipRecord& byLabel(const std::vector<TipRecord>& records, const std::string& label) {
  for (const TipRecord& r : records) {
    if (r.command.label == label) return r;
  }
  throw std::runtime_error("no step labelled " + label);
}

}  // namespace

TEST(DemoOutput, RecordMatchesSequenceStatesAndPhysics) {
  ASSERT_TRUE(waitForFile(output_file, 90.0)) << "the player wrote no " << output_file;
  const std::vector<TipRecord> records = readTipCsvFile(output_file);
  const std::vector<TendonStep> steps = loadTendonSequence(sequence_file, 10.0);
  ASSERT_EQ(records.size(), steps.size());
  for (std::size_t k = 0; k < steps.size(); ++k) {
    EXPECT_EQ(records[k].step, static_cast<int>(k) + 1);
    EXPECT_EQ(records[k].command.label, steps[k].label);
    EXPECT_EQ(records[k].command.tension, steps[k].tension);
    EXPECT_TRUE(records[k].converged) << steps[k].label;
  }

  // Every recorded tip is the tip of a state the simulator published for those tensions (when this node saw it).
  std::size_t matched = 0;
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const TipRecord& r : records) {
      bool seen = false, equal = false;
      for (const kt_msgs::LimbState& s : states) {
        if (std::equal(r.command.tension.begin(), r.command.tension.end(), s.tension.begin())) {
          seen = true;
          const double tolerance = 1e-9;  // the CSV holds nanometres
          equal = equal || (std::abs(s.tip_pose.position.x - r.tip[0]) < tolerance &&
                            std::abs(s.tip_pose.position.y - r.tip[1]) < tolerance &&
                            std::abs(s.tip_pose.position.z - r.tip[2]) < tolerance);
        }
      }
      if (seen) {
        EXPECT_TRUE(equal) << r.command.label << ": the CSV tip is not the published state's";
        ++matched;
      }
    }
  }
  EXPECT_GE(matched, records.size() / 2) << "saw too few of the states to compare";

  // The player waited for this node too: every step's command reached it, once and in order.
  {
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_EQ(commands.size(), steps.size()) << "the player did not wait for its second subscriber";
    for (std::size_t k = 0; k < steps.size(); ++k) {
      EXPECT_TRUE(std::equal(steps[k].tension.begin(), steps[k].tension.end(), commands[k].tension.begin()))
          << steps[k].label;
    }
  }

  // The hanging limb: straight at rest, bends toward the pulled tendon, symmetric, straight under co-contraction.
  const double eps = 1e-9;
  const TipRecord& rest = byLabel(records, "relax");
  EXPECT_NEAR(rest.tip[0], 0.6, eps);
  EXPECT_NEAR(rest.tip[1], 0.0, eps);
  EXPECT_NEAR(rest.tip[2], 0.0, eps);
  const TipRecord& t1 = byLabel(records, "pull_T1");
  const TipRecord& t2 = byLabel(records, "pull_T2");
  const TipRecord& t3 = byLabel(records, "pull_T3");
  const TipRecord& t4 = byLabel(records, "pull_T4");
  EXPECT_GT(t1.tip[1], 0.05);
  EXPECT_NEAR(t1.tip[2], 0.0, eps);
  EXPECT_GT(t2.tip[2], 0.05);
  EXPECT_LT(t3.tip[1], -0.05);
  EXPECT_LT(t4.tip[2], -0.05);
  EXPECT_NEAR(t1.tip[1], -t3.tip[1], 1e-7);
  EXPECT_NEAR(t1.tip[1], t2.tip[2], 1e-7);
  EXPECT_NEAR(t1.tip[0], t2.tip[0], 1e-7);
  const TipRecord& co = byLabel(records, "co_contract");
  EXPECT_NEAR(co.tip[1], 0.0, 1e-7);
  EXPECT_NEAR(co.tip[2], 0.0, 1e-7);
  const TipRecord& diagonal = byLabel(records, "diagonal_T1_T2");
  EXPECT_GT(diagonal.tip[1], 0.05);
  EXPECT_NEAR(diagonal.tip[1], diagonal.tip[2], 1e-7);
  const TipRecord& again = byLabel(records, "relax_again");
  EXPECT_NEAR(again.tip[0], 0.6, 1e-7);

  std::error_code ec;
  std::filesystem::remove(output_file, ec);
  std::filesystem::remove(std::filesystem::path(output_file).parent_path(), ec);  // only if now empty
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_demo_output");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  pnh.getParam("output_file", output_file);
  pnh.getParam("sequence_file", sequence_file);
  ros::WallDuration(pnh.param("subscribe_delay", 0.0)).sleep();
  ros::Subscriber sub = nh.subscribe("kt/limb_state", 1000, onState);
  ros::Subscriber command_sub = nh.subscribe("kt/tendon_command", 1000, onCommand);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return result;
}
