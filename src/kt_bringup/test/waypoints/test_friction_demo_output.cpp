// What demo_friction.launch leaves, checked after the run by friction_demo.sh: the tracking report (a row per goal,
// the summary, the share within the tolerance, approach maneuvers used) and the picture (the limb, the tip trail and
// the goals, where the camera of marker_snapshot_node's defaults sees them).
// Usage: test_friction_demo_output REPORT PNG GOALS MIN_WITHIN   (GOALS rows expected, MIN_WITHIN of them <= 0.5 mm)
#include "offscreen_renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

using kt_bringup::render::Camera;
using kt_bringup::render::RenderOptions;
using kt_common::Image;
using kt_common::Rgb;

namespace {

std::string report_path, png_path;
int expected_goals = 0, min_within = 0;
constexpr double kToleranceMm = 0.5;  // demo_friction.launch's tolerance

struct Row {
  int goal = 0, commands = 0, converged = 0;
  Eigen::Vector3d goal_position;
  double error_mm = NAN;
};

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string f; std::getline(in, f, ',');) out.push_back(f);
  return out;
}

struct Report {
  std::vector<Row> rows;
  std::vector<std::string> comments;
};

Report readReport() {
  Report r;
  std::ifstream in(report_path);
  EXPECT_TRUE(in) << "no report " << report_path;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("goal,stamp_ns,goal_x_m,goal_y_m,goal_z_m,commands,", 0), 0u) << line;
  while (std::getline(in, line)) {
    if (line.rfind('#', 0) == 0) {
      r.comments.push_back(line);
      continue;
    }
    const std::vector<std::string> f = fields(line);
    EXPECT_GE(f.size(), 15u) << line;
    if (f.size() < 15) continue;
    Row row;
    row.goal = std::stoi(f[0]);
    row.goal_position = Eigen::Vector3d(std::stod(f[2]), std::stod(f[3]), std::stod(f[4]));
    row.commands = std::stoi(f[5]);
    row.error_mm = f[13].empty() ? NAN : std::stod(f[13]);
    row.converged = f[14].empty() ? 0 : std::stoi(f[14]);
    r.rows.push_back(row);
  }
  return r;
}

int colourDistance(Rgb a, Rgb b) { return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b); }

// The marker colours at full opacity (ik_markers.cpp's trail, waypoint_player's goals); lines are drawn unlit.
const Rgb kTrail{255, 204, 25};
bool isGoalMarker(Rgb c) { return c.r > 120 && c.b > 120 && c.g < 90; }  // magenta, lit or in shadow

}  // namespace

TEST(FrictionDemo, ReportHasEveryGoalItsSummaryAndReachesTheGoals) {
  const Report report = readReport();
  ASSERT_EQ(static_cast<int>(report.rows.size()), expected_goals);
  int within = 0, maneuvers = 0;
  for (std::size_t k = 0; k < report.rows.size(); ++k) {
    const Row& row = report.rows[k];
    EXPECT_EQ(row.goal, static_cast<int>(k) + 1);
    EXPECT_EQ(row.converged, 1) << "goal " << row.goal;
    EXPECT_GE(row.commands, 1) << "goal " << row.goal;
    EXPECT_LE(row.commands, 10) << "goal " << row.goal << ": more than steps_per_waypoint";
    within += row.error_mm <= kToleranceMm;
    maneuvers += row.commands > 1;
  }
  EXPECT_GE(within, min_within) << "goals within " << kToleranceMm << " mm";
  // The limb is hysteretic: from the previous goal's friction state one command rarely reaches the next goal (on a
  // frictionless limb every goal takes one).
  EXPECT_GE(2 * maneuvers, expected_goals) << "goals that took more than one command";

  ASSERT_FALSE(report.comments.empty()) << "no summary line";
  const std::regex summary(R"(# goals (\d+), reached (\d+), error mean ([\d.]+) mm, std ([\d.]+) mm, max ([\d.]+) mm)");
  std::smatch m;
  ASSERT_TRUE(std::regex_match(report.comments.back(), m, summary)) << report.comments.back();
  EXPECT_EQ(std::stoi(m[1]), expected_goals);
  EXPECT_EQ(std::stoi(m[2]), expected_goals);
  EXPECT_LT(std::stod(m[3]), 1.0) << "mean error, mm";
}

TEST(FrictionDemo, PictureShowsTheLimbTheTipTrailAndTheGoals) {
  const Image image = kt_common::readPng(png_path);
  const Camera camera;  // marker_snapshot_node's defaults, which the demo keeps
  ASSERT_EQ(image.width(), camera.width);
  ASSERT_EQ(image.height(), camera.height);
  const Rgb background = RenderOptions{}.background;

  // The limb: its proximal part hangs along +x whatever the tensions.
  for (double x : {0.05, 0.1, 0.15}) {
    const auto px = kt_bringup::render::project(camera, Eigen::Vector3d(x, 0.0, 0.0));
    ASSERT_TRUE(px);
    const Rgb c = image.pixel(static_cast<int>(std::lround(px->x())), static_cast<int>(std::lround(px->y())));
    EXPECT_GT(colourDistance(c, background), 30) << "no limb at x = " << x << " m";
  }

  // The trail: the trail's own colour on a good stretch of pixels (a 2 mm line over the goals and the maneuvers).
  int trail = 0, goal_coloured = 0;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const Rgb c = image.pixel(x, y);
      trail += colourDistance(c, kTrail) < 40;
      goal_coloured += isGoalMarker(c);
    }
  }
  std::cout << "pixels: trail " << trail << ", goals " << goal_coloured << std::endl;
  EXPECT_GT(trail, 300) << "pixels of the tip trail's colour";
  EXPECT_GT(goal_coloured, 10 * expected_goals / 2) << "pixels of the goals' colour";

  // The goals: each one's marker where it projects (within 3 px); the last hides behind the tip's sphere, another
  // may hide behind the limb.
  const Report report = readReport();
  int seen = 0;
  for (const Row& row : report.rows) {
    const auto px = kt_bringup::render::project(camera, row.goal_position);
    ASSERT_TRUE(px);
    bool found = false;
    for (int dy = -3; dy <= 3 && !found; ++dy) {
      for (int dx = -3; dx <= 3 && !found; ++dx) {
        const int x = static_cast<int>(std::lround(px->x())) + dx, y = static_cast<int>(std::lround(px->y())) + dy;
        found = x >= 0 && y >= 0 && x < image.width() && y < image.height() && isGoalMarker(image.pixel(x, y));
      }
    }
    seen += found;
  }
  std::cout << "goal markers seen: " << seen << " of " << report.rows.size() << std::endl;
  EXPECT_GE(seen, expected_goals - 2) << "goal markers where the goals project";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  if (argc != 5) {
    std::cerr << "usage: test_friction_demo_output REPORT PNG GOALS MIN_WITHIN\n";
    return 2;
  }
  report_path = argv[1];
  png_path = argv[2];
  expected_goals = std::atoi(argv[3]);
  min_within = std::atoi(argv[4]);
  return RUN_ALL_TESTS();
}
