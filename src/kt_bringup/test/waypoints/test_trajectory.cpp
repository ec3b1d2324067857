// The goal trajectories: shapes and planes, the reachable shell, the waypoint file's errors, random points.
#include "waypoints/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

using namespace kt_bringup;

namespace {

std::string errorOf(const std::string& text) {
  std::istringstream in(text);
  try {
    parseWaypoints(in, "goals.txt");
  } catch (const TrajectoryError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Circle, RadiusCentreAndPlane) {
  const Point centre(0.4, 0.01, -0.02);
  for (Plane plane : {Plane::kYZ, Plane::kXZ, Plane::kXY}) {
    const std::vector<Point> points = circle(centre, 0.1, plane, 16);
    ASSERT_EQ(points.size(), 16u);
    const int normal = plane == Plane::kYZ ? 0 : plane == Plane::kXZ ? 1 : 2;
    Point mean = Point::Zero();
    for (const Point& p : points) {
      EXPECT_NEAR((p - centre).norm(), 0.1, 1e-12);
      EXPECT_NEAR(p[normal], centre[normal], 1e-12);
      mean += p / 16.0;
    }
    EXPECT_LT((mean - centre).norm(), 1e-12);
  }
  // yz: the first point along +y, a quarter turn later along +z.
  const std::vector<Point> yz = circle(centre, 0.1, Plane::kYZ, 4);
  EXPECT_LT((yz[0] - (centre + Point(0, 0.1, 0))).norm(), 1e-12);
  EXPECT_LT((yz[1] - (centre + Point(0, 0, 0.1))).norm(), 1e-12);
}

TEST(FigureEight, CrossesItsCentreTwiceAndSpansTheRadius) {
  const Point centre(0.5, 0.0, 0.1);
  const std::vector<Point> points = figureEight(centre, 0.08, Plane::kYZ, 8);
  ASSERT_EQ(points.size(), 8u);
  EXPECT_LT((points[0] - centre).norm(), 1e-12);  // t = 0
  EXPECT_LT((points[4] - centre).norm(), 1e-12);  // t = pi: the crossing
  EXPECT_NEAR(points[2].y() - centre.y(), 0.08, 1e-12);
  EXPECT_NEAR(points[6].y() - centre.y(), -0.08, 1e-12);
  for (const Point& p : points) {
    EXPECT_NEAR(p.x(), centre.x(), 1e-12);
    EXPECT_LE(std::abs(p.z() - centre.z()), 0.04 + 1e-12);
  }
  // The two lobes are mirror images.
  EXPECT_NEAR(points[1].z() - centre.z(), points[5].z() - centre.z(), 1e-12);
  EXPECT_NEAR(points[1].y() - centre.y(), -(points[5].y() - centre.y()), 1e-12);
}

TEST(Shapes, BadOptionsAreErrors) {
  EXPECT_THROW(circle(Point::Zero(), 0.0, Plane::kYZ, 4), TrajectoryError);
  EXPECT_THROW(circle(Point::Zero(), NAN, Plane::kYZ, 4), TrajectoryError);
  EXPECT_THROW(figureEight(Point::Zero(), 0.1, Plane::kYZ, 0), TrajectoryError);
  EXPECT_THROW(circle(Point(NAN, 0, 0), 0.1, Plane::kYZ, 4), TrajectoryError);
  EXPECT_EQ(parsePlane("YZ"), Plane::kYZ);
  EXPECT_EQ(parsePlane("xy"), Plane::kXY);
  EXPECT_THROW(parsePlane("zz"), TrajectoryError);
}

TEST(WaypointFile, ParsesBlanksCommasAndComments) {
  std::istringstream in("# goals\n0.5 0.1 0\n\n0.4,-0.1,0.05  # comment\n\t0.3\t0\t0.2\r\n");
  const std::vector<Point> points = parseWaypoints(in, "goals.txt");
  ASSERT_EQ(points.size(), 3u);
  EXPECT_EQ(points[1], Point(0.4, -0.1, 0.05));
  EXPECT_EQ(points[2], Point(0.3, 0.0, 0.2));
}

TEST(WaypointFile, ErrorsNameTheLine) {
  EXPECT_EQ(errorOf("0.5 0 0\n\n0.5 0\n"), "goals.txt:3: expected 3 numbers \"x y z\" (m), got 2 fields");
  EXPECT_EQ(errorOf("# c\n0.5 0 zero\n"), "goals.txt:2: 'zero' is not a finite number");
  EXPECT_EQ(errorOf("0.5 0 nan\n"), "goals.txt:1: 'nan' is not a finite number");
  EXPECT_EQ(errorOf("0.5 0 0 1\n"), "goals.txt:1: expected 3 numbers \"x y z\" (m), got 4 fields");
  EXPECT_EQ(errorOf("# only a comment\n"), "goals.txt: no waypoints (expected lines \"x y z\" in metres)");
  EXPECT_THROW(loadWaypointFile("/nonexistent/goals.txt"), TrajectoryError);
}

TEST(RandomPoints, AreSimulatorTipsAndRepeatWithTheSeed) {
  const kt_cosserat_sim::LimbModel model;
  const std::vector<Point> a = randomReachablePoints(5, 7, model);
  const std::vector<Point> b = randomReachablePoints(5, 7, model);
  const std::vector<Point> c = randomReachablePoints(5, 8, model);
  ASSERT_EQ(a.size(), 5u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // Each point is the tip of some admissible tensions: recompute them from the same draw, cold.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> tension(0.0, model.max_tension);
  for (const Point& p : a) {
    kt_cosserat_sim::Tensions t;
    for (int i = 0; i < t.size(); ++i) t[i] = tension(rng);
    auto solver = kt_cosserat_sim::makeForwardSolver(model, kt_cosserat_sim::SolverOptions{});
    EXPECT_LT((solver->solve(t).tipPosition() - p).norm(), 1e-7);
    EXPECT_LE(p.norm(), model.geometry.length + 1e-9);  // inextensible
  }
}

TEST(ShellProfile, LiftsOntoTheTipsOfTheLimb) {
  const kt_cosserat_sim::LimbModel model;
  const ShellProfile shell(model);
  EXPECT_GT(shell.maxRadius(), 0.25);  // the README's Table I: |y| up to 0.274 m
  EXPECT_LT(shell.maxRadius(), 0.30);
  EXPECT_NEAR(shell.lift(Point(0.3, 0, 0)).x(), 0.6, 1e-9);  // on the axis: the rest tip
  // A lifted point is a tip: tendon 2 alone bends toward +z, so (x, 0, r) must be its tip for some tension.
  const Point lifted = shell.lift(Point(0.0, 0.0, 0.15));
  EXPECT_EQ(lifted.z(), 0.15);
  auto solver = kt_cosserat_sim::makeForwardSolver(model, kt_cosserat_sim::SolverOptions{});
  double lo = 0.0, hi = 3.0;  // below the widest reach
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (solver->solve(kt_cosserat_sim::Tensions(0, mid, 0, 0)).tipPosition().z() < 0.15 ? lo : hi) = mid;
  }
  EXPECT_NEAR(solver->solve(kt_cosserat_sim::Tensions(0, lo, 0, 0)).tipPosition().x(), lifted.x(), 1e-6);
  EXPECT_THROW(shell.lift(Point(0.3, 0.3, 0.0)), TrajectoryError);
}
