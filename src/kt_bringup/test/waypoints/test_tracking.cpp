// Pairing goals, commands and limb states; the summary; the CSV.
#include "bag_report/tracking.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

using namespace kt_bringup;

TEST(Tracking, PairsTheStateAfterTheLastCommandOfEachGoal) {
  const std::vector<GoalEvent> goals = {{1.0, 100, "limb_base", {0.5, 0.1, 0.0}},
                                        {2.0, 200, "limb_base", {0.5, 0.0, 0.1}},
                                        {3.0, 300, "limb_base", {0.4, 0.0, 0.0}}};
  const std::vector<CommandEvent> commands = {{1.01, 100, {1, 0, 0, 0}},
                                              {1.05, 100, {1.5, 0, 0, 0}},  // two model steps for goal 1
                                              {2.01, 200, {0, 1, 0, 0}}};   // goal 3: none
  const std::vector<StateEvent> states = {
      {1.00, "limb_base", {1.5, 0, 0, 0}, {9, 9, 9}, true},  // before the command: the old limb
      {1.02, "limb_base", {1, 0, 0, 0}, {0, 0, 0}, true},    // the first step
      {1.06, "limb_base", {1.5, 0, 0, 0}, {0.5, 0.1, 0.003}, true},
      {1.10, "limb_base", {1.5, 0, 0, 0}, {7, 7, 7}, true},  // republished later
      {2.02, "limb_base", {0, 1, 0, 0}, {0.5, 0.004, 0.1}, false}};
  const std::vector<TrackingRow> rows = pairTracking(goals, commands, states);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].commands, 2);
  ASSERT_TRUE(rows[0].reached);
  EXPECT_NEAR(rows[0].error(), 0.003, 1e-12);
  ASSERT_TRUE(rows[1].reached);
  EXPECT_NEAR(rows[1].error(), 0.004, 1e-12);
  EXPECT_FALSE(rows[1].reached->converged);
  EXPECT_FALSE(rows[2].reached);
  EXPECT_EQ(rows[2].problem, "no command");
  EXPECT_TRUE(std::isnan(rows[2].error()));

  const TrackingSummary s = summarize(rows);
  EXPECT_EQ(s.goals, 3);
  EXPECT_EQ(s.reached, 2);
  EXPECT_NEAR(s.mean, 0.0035, 1e-12);
  EXPECT_NEAR(s.std, 0.0005, 1e-12);
  EXPECT_NEAR(s.max, 0.004, 1e-12);
  EXPECT_EQ(summaryLine(s), "goals 3, reached 2, error mean 3.50 mm, std 0.50 mm, max 4.00 mm");

  std::ostringstream csv;
  writeTrackingCsv(csv, rows);
  std::istringstream lines(csv.str());
  std::string header, first, second, third;
  std::getline(lines, header);
  std::getline(lines, first);
  std::getline(lines, second);
  std::getline(lines, third);
  EXPECT_EQ(header.rfind("goal,stamp_ns,goal_x_m", 0), 0u);
  EXPECT_EQ(first,
            "1,100,0.500000000,0.100000000,0.000000000,2,1.5,0,0,0,0.500000000,0.100000000,0.003000000,3.000,1,");
  EXPECT_EQ(third, "3,300,0.400000000,0.000000000,0.000000000,0,,,,,,,,,,no command");
}

TEST(Tracking, NoStateAfterTheCommandOrAnotherFrameIsNoResult) {
  const std::vector<GoalEvent> goals = {{1.0, 1, "limb_base", {0.5, 0, 0}}, {2.0, 2, "world", {0.5, 0, 0}}};
  const std::vector<CommandEvent> commands = {{1.1, 1, {2, 0, 0, 0}}, {2.1, 2, {3, 0, 0, 0}}};
  const std::vector<StateEvent> states = {{1.05, "limb_base", {2, 0, 0, 0}, {0.5, 0, 0}, true},
                                          {2.2, "limb_base", {3, 0, 0, 0}, {0.5, 0, 0}, true}};
  const std::vector<TrackingRow> rows = pairTracking(goals, commands, states);
  EXPECT_EQ(rows[0].problem, "no limb state after the command");
  EXPECT_EQ(rows[1].problem, "goal in world, state in limb_base");
  EXPECT_EQ(summarize(rows).reached, 0);
}

// A NaN goal or tip once was counted as reached ("error mean nan mm").
TEST(Tracking, ANonFiniteGoalOrTipIsNeverReached) {
  const double nan = std::nan("");
  const std::vector<GoalEvent> goals = {{1.0, 100, "limb_base", {nan, 0.0, 0.0}},
                                        {2.0, 200, "limb_base", {0.5, 0.0, 0.0}},
                                        {3.0, 300, "limb_base", {0.5, 0.0, 0.01}}};
  const std::vector<CommandEvent> commands = {
      {1.01, 100, {1, 0, 0, 0}}, {2.01, 200, {0, 1, 0, 0}}, {3.01, 300, {0, 0, 1, 0}}};
  const std::vector<StateEvent> states = {{1.02, "limb_base", {1, 0, 0, 0}, {0.5, 0, 0}, true},
                                          {2.02, "limb_base", {0, 1, 0, 0}, {0.5, nan, 0}, true},
                                          {3.02, "limb_base", {0, 0, 1, 0}, {0.5, 0, 0.012}, true}};
  const std::vector<TrackingRow> rows = pairTracking(goals, commands, states);
  ASSERT_EQ(3u, rows.size());
  EXPECT_FALSE(rows[0].reached);
  EXPECT_EQ("goal is not finite", rows[0].problem);
  EXPECT_FALSE(rows[1].reached);
  EXPECT_EQ("limb state tip is not finite", rows[1].problem);
  ASSERT_TRUE(rows[2].reached);
  const TrackingSummary s = summarize(rows);
  EXPECT_EQ(1, s.reached);
  EXPECT_NEAR(0.002, s.mean, 1e-12);
  EXPECT_EQ(std::string::npos, summaryLine(s).find("nan")) << summaryLine(s);
}

TEST(Tracking, TheReportFileRefusesItsInputAndAnExistingFileWithoutForce) {
  char directory[] = "/tmp/test_tracking.XXXXXX";
  ASSERT_NE(nullptr, mkdtemp(directory));
  const std::string dir = directory, bag = dir + "/session.bag", csv = dir + "/report.csv";
  std::ofstream(bag) << "bag bytes";
  const std::vector<TrackingRow> rows = pairTracking({{1.0, 1, "", {0.5, 0, 0}}}, {}, {});
  EXPECT_THROW(writeTrackingReport(kt_common::OutputTarget{bag, true, {bag}, false}, rows),
               std::runtime_error);
  std::ifstream in(bag);
  EXPECT_EQ("bag bytes", std::string(std::istreambuf_iterator<char>(in), {}));
  writeTrackingReport(kt_common::OutputTarget{csv, false, {bag}, false}, rows);
  EXPECT_THROW(writeTrackingReport(kt_common::OutputTarget{csv, false, {bag}, false}, rows),
               std::runtime_error);
  writeTrackingReport(kt_common::OutputTarget{csv, true, {bag}, false}, rows);
  writeTrackingReport(dir + "/live/report.csv", rows);  // the live node's form: folders made, replaced each time
  writeTrackingReport(dir + "/live/report.csv", rows);
  std::ifstream live(dir + "/live/report.csv");
  EXPECT_EQ(0u, std::string(std::istreambuf_iterator<char>(live), {}).find("goal,stamp_ns"));
  std::system(("rm -rf '" + dir + "'").c_str());
}
