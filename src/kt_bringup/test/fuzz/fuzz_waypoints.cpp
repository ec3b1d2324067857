// Fuzzes the waypoint file parser of waypoint_player (kt_bringup's parseWaypoints, the body of loadWaypointFile):
// it must accept only points of three finite numbers, or throw its TrajectoryError naming the line.
#include <cmath>
#include <sstream>
#include <string>

#include "kt_common/testing/fuzz_driver.hpp"
#include "waypoints/trajectory.hpp"

int main(int argc, char** argv) {
  kt_common::fuzz::Target target;
  target.name = "waypoints";
  target.dictionary = {"nan",   "inf",    "-inf",  "1e308", "1e309",
                       "-0",    "1e-320", "0x1p3", "#",     ",",
                       "\t",    "\r\n",   "  ",    "0.5",   "99999999999999999999",
                       "1,2,3", ".",      "e5"};
  target.run = [](const std::string& input) {
    std::vector<kt_bringup::Point> points;
    try {
      std::istringstream in(input);
      points = kt_bringup::parseWaypoints(in, "fuzz");
    } catch (const kt_bringup::TrajectoryError&) {
      return false;
    }
    if (points.empty()) throw kt_common::fuzz::Finding("parseWaypoints returned no points without an error");
    for (const auto& p : points) {
      if (!p.allFinite()) throw kt_common::fuzz::Finding("parseWaypoints accepted a non-finite point");
    }
    return true;
  };
  return kt_common::fuzz::fuzzMain(argc, argv, target);
}
