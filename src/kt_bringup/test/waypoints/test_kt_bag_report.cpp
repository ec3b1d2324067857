// kt_bag_report as a process on bags written here (rosbag's API, no master): --csv never replaces its input bag, an
// existing file (without --force), a device or a FIFO; a failed write is an error; a NaN goal is never reached; a
// topic of the wrong type is named with both types ("--csv good.bag" once overwrote the bag; a wrong type once ended in "Buffer Overrun");
// crafted array lengths are refused in bounded memory.
#include <geometry_msgs/PointStamped.h>
#include <kt_msgs/LimbState.h>
#include <kt_msgs/TendonForces.h>
#include <rosbag/bag.h>
#include <std_msgs/String.h>

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <string>

#include "kt_common/testing/file_patch.hpp"
#include "kt_common/testing/run_process.hpp"


namespace {

class KtBagReport : public ::testing::Test {
 protected:
  void SetUp() override {
    char directory[] = "/tmp/test_kt_bag_report.XXXXXX";
    ASSERT_NE(nullptr, mkdtemp(directory));
    dir_ = directory;
  }
  void TearDown() override { kt_common::runProcess("rm -rf '" + dir_ + "'", ""); }

  // `goals` goals, each with its command and the limb state that reports it; the goals at x = `goal_x`.
  std::string writeSession(const std::string& name, double goal_x, int goals = 1) {
    const std::string path = dir_ + "/" + name;
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    for (int i = 0; i < goals; ++i) {
      const ros::Time t(1 + i, 0);
      geometry_msgs::PointStamped goal;
      goal.header.stamp = t;
      goal.header.frame_id = "limb_base";
      goal.point.x = goal_x;
      goal.point.y = 0.1;
      bag.write("/kt/goal", t, goal);
      kt_msgs::TendonForces command;
      command.header.stamp = t;
      command.tension = {1.0 + i, 0.0, 0.0, 0.0};
      bag.write("/kt/tendon_command", t + ros::Duration(0.01), command);
      kt_msgs::LimbState state;
      state.header.frame_id = "limb_base";
      state.tension = command.tension;
      state.tip_pose.position.x = 0.5;
      state.tip_pose.position.y = 0.1;
      state.tip_pose.position.z = 0.003;
      state.converged = true;
      bag.write("/kt/limb_state", t + ros::Duration(0.02), state);
    }
    bag.close();
    return path;
  }

  kt_common::ProcessResult report(const std::string& args, const std::string& prefix = "") {
    return kt_common::runProcess(prefix + "'" + KT_BAG_REPORT_BINARY + "' " + args, "");
  }

  std::string dir_;
};

}  // namespace

TEST_F(KtBagReport, WritesTheCsvAndRefusesAnExistingOneWithoutForce) {
  const std::string bag = writeSession("session.bag", 0.5);
  const std::string csv = dir_ + "/report.csv";
  const kt_common::ProcessResult first = report("'" + bag + "' --csv '" + csv + "'");
  ASSERT_EQ(0, first.status) << first.err;
  EXPECT_NE(std::string::npos, first.out.find("# goals 1, reached 1, error mean 3.00 mm")) << first.out;
  EXPECT_EQ(first.out, kt_common::readWholeFile(csv));

  kt_common::runProcess("echo mine > '" + csv + "'", "");
  const kt_common::ProcessResult refused = report("'" + bag + "' --csv '" + csv + "'");
  EXPECT_EQ(1, refused.status);
  EXPECT_NE(std::string::npos, refused.err.find("exists (use --force to replace it)")) << refused.err;
  EXPECT_EQ("mine\n", kt_common::readWholeFile(csv));
  const kt_common::ProcessResult forced = report("'" + bag + "' --csv '" + csv + "' --force");
  EXPECT_EQ(0, forced.status) << forced.err;
  EXPECT_EQ(first.out, kt_common::readWholeFile(csv));
}

TEST_F(KtBagReport, NeverWritesOverItsInputBagADeviceOrAFifo) {
  const std::string bag = writeSession("session.bag", 0.5);
  const std::string bytes = kt_common::readWholeFile(bag);
  kt_common::runProcess("ln -s '" + bag + "' '" + dir_ + "/link.bag'", "");
  for (const std::string& target : {bag, dir_ + "/link.bag", dir_ + "/./session.bag"}) {
    const kt_common::ProcessResult refused = report("'" + bag + "' --csv '" + target + "' --force");
    EXPECT_EQ(1, refused.status) << target;
    EXPECT_NE(std::string::npos, refused.err.find("is the input")) << target << ": " << refused.err;
  }
  EXPECT_EQ(bytes, kt_common::readWholeFile(bag));

  const std::string device = kt_common::characterDeviceIn(dir_);
  ASSERT_EQ(0, mkfifo((dir_ + "/fifo").c_str(), 0644));
  for (const std::string& target : {device, std::string("/dev/null"), dir_ + "/fifo"}) {
    const kt_common::ProcessResult refused = report("'" + bag + "' --csv '" + target + "' --force");
    EXPECT_EQ(1, refused.status) << target;
    EXPECT_NE(std::string::npos, refused.err.find("not a regular file")) << target << ": " << refused.err;
  }
  EXPECT_TRUE(kt_common::isCharacterDevice(device));
  EXPECT_TRUE(kt_common::isCharacterDevice("/dev/null"));
  EXPECT_EQ(0, report("'" + bag + "' --csv '" + dir_ + "/good.csv'").status);  // a good target still works
}

TEST_F(KtBagReport, AFailedWriteIsAnErrorAndLeavesNoFile) {
  const std::string bag = writeSession("session.bag", 0.5, 20);  // a CSV of about 4 KB
  // RLIMIT_FSIZE 512 bytes (one of sh's blocks): room for the error message, not for the CSV; stdout (the same
  // CSV) to /dev/null. SIGXFSZ ignored: librospack rewrites ~/.ros/.rospack_cache when a ROS library loads, which
  // the limit would otherwise kill before kt_bag_report runs.
  const kt_common::ProcessResult failed =
      report("'" + bag + "' --csv '" + dir_ + "/out/report.csv' > /dev/null", "ulimit -f 1; trap '' XFSZ; exec ");
  EXPECT_EQ(1, failed.status) << failed.err;
  EXPECT_NE(std::string::npos, failed.err.find("File too large")) << failed.err;
  EXPECT_EQ("session.bag\n", kt_common::runProcess("ls -A '" + dir_ + "'", "").out);  // no report, temporary or folder
}

TEST_F(KtBagReport, ANanGoalIsNotReached) {
  const std::string bag = writeSession("nan.bag", std::nan(""));
  const kt_common::ProcessResult run = report("'" + bag + "'");
  EXPECT_EQ(0, run.status) << run.err;
  EXPECT_NE(std::string::npos, run.out.find("goal is not finite")) << run.out;
  EXPECT_NE(std::string::npos, run.out.find("# goals 1, reached 0")) << run.out;
  EXPECT_EQ(std::string::npos, run.out.find("nan mm")) << run.out;
}

TEST_F(KtBagReport, ATopicOfTheWrongTypeIsNamedWithBothTypes) {
  const std::string path = dir_ + "/wrong.bag";
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    std_msgs::String text;
    text.data = "not a point";
    bag.write("/kt/goal", ros::Time(1, 0), text);
  }
  const kt_common::ProcessResult run = report("'" + path + "'");
  EXPECT_EQ(1, run.status);
  EXPECT_NE(std::string::npos,
            run.err.find("topic /kt/goal has type std_msgs/String, expected geometry_msgs/PointStamped"))
      << run.err;
  EXPECT_EQ(0, report("'" + writeSession("good.bag", 0.5) + "'").status);
}

// A LimbState whose backbone[] claims 10 M points (247 MB before its refusal) or 178 956 971 (24 bytes each wraps to
// 8 in roscpp's uint32 byte count: about 13 GB) is refused before anything is allocated, naming topic, message and
// field, under a 2 GiB address-space limit and with a peak resident set below 200 MB; the clean session then gives
// its report.
TEST_F(KtBagReport, CraftedBackboneLengthsAreRefusedInBoundedMemory) {
  const std::string bag = writeSession("session.bag", 0.5);
  // The state's tip z, its orientation (zero), its empty backbone[], converged.
  double z = 0.003;
  std::string tip_z(8, '\0');
  std::memcpy(tip_z.data(), &z, 8);
  const std::string backbone = tip_z + std::string(32, '\0') + kt_common::uint32Bytes(0) + "\x01";
  for (const std::uint32_t count : {10000000u, 178956971u}) {
    kt_common::writePatchedCopy(bag, dir_ + "/crafted.bag", backbone, backbone.substr(0, 40) + kt_common::uint32Bytes(count) + "\x01");
    const kt_common::ProcessResult run = report("'" + dir_ + "/crafted.bag'", "ulimit -v 2097152; ");
    EXPECT_EQ(1, run.status) << run.err;
    EXPECT_NE(std::string::npos, run.err.find(dir_ + "/crafted.bag: /kt/limb_state message 1: backbone[] has " +
                                              std::to_string(count) + " elements; at most 200000 are read"))
        << run.err;
    EXPECT_LT(run.peak_rss_kb, 200 * 1024) << count;
  }
  const kt_common::ProcessResult clean = report("'" + bag + "'");
  EXPECT_EQ(0, clean.status) << clean.err;
  EXPECT_NE(std::string::npos, clean.out.find("# goals 1, reached 1, error mean 3.00 mm")) << clean.out;
}
