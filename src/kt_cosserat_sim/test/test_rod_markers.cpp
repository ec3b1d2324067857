// The rviz markers of a solved shape, without a master.
#include "rod_markers.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>

using namespace kt_cosserat_sim;
using namespace kt_cosserat_sim::limb_sim;
using visualization_msgs::Marker;

namespace {

struct Fixture : ::testing::Test {
  void SetUp() override {
    tensions << 6.0, 0.0, 0.0, 2.0;
    shape = makeForwardSolver(model, options)->solve(tensions);
    ASSERT_TRUE(shape.converged) << shape.message;
    header.frame_id = "limb_base";
  }
  LimbModel model;
  SolverOptions options;
  Tensions tensions;
  RodSolution shape;
  std_msgs::Header header;
};

Eigen::Vector3d vec(const geometry_msgs::Point& p) { return {p.x, p.y, p.z}; }

}  // namespace

TEST_F(Fixture, TubeTendonsAndTip) {
  RodMarkerOptions o;
  o.tube_sides = 12;
  const visualization_msgs::MarkerArray array = makeRodMarkers(shape, model, true, header, o);
  ASSERT_EQ(array.markers.size(), 1u + kTendonCount + 1u);
  for (const Marker& m : array.markers) {
    EXPECT_EQ(m.header.frame_id, "limb_base");
    EXPECT_EQ(m.action, Marker::ADD);
    EXPECT_TRUE(m.frame_locked);
    EXPECT_DOUBLE_EQ(m.pose.orientation.w, 1.0);
  }
  const Marker& tube = array.markers[0];
  EXPECT_EQ(tube.type, Marker::TRIANGLE_LIST);
  EXPECT_EQ(tube.ns, kTubeNamespace);
  EXPECT_EQ(tube.points.size(), tubeVertexCount(options.nodes, 12));
  EXPECT_EQ(tube.points.size(), 6u * 12u * (options.nodes - 1) + 6u * 12u);
  EXPECT_EQ(tube.colors.size(), tube.points.size());
  EXPECT_EQ(tube.points.size() % 3, 0u);

  for (int i = 0; i < kTendonCount; ++i) {
    const Marker& line = array.markers[1 + i];
    EXPECT_EQ(line.type, Marker::LINE_STRIP);
    EXPECT_EQ(line.ns, kTendonNamespace);
    EXPECT_EQ(line.id, i + 1);
    EXPECT_GT(line.scale.x, 0.0);
    ASSERT_EQ(line.points.size(), shape.tendon_paths[i].size());
    EXPECT_TRUE(vec(line.points.front()).isApprox(shape.tendon_paths[i].front()));
    EXPECT_TRUE(vec(line.points.back()).isApprox(shape.tendon_paths[i].back()));
    for (std::size_t k = 0; k < line.points.size(); ++k) {
      EXPECT_EQ(vec(line.points[k]), shape.tendon_paths[i][k]);
    }
  }
  // The most loaded tendon (1, at 6 N) is more saturated than a slack one (2, 0 N): less white in it.
  auto white = [](const std_msgs::ColorRGBA& c) { return std::min({c.r, c.g, c.b}); };
  EXPECT_LT(white(array.markers[1].color), white(array.markers[2].color));

  const Marker& tip = array.markers.back();
  EXPECT_EQ(tip.type, Marker::SPHERE);
  EXPECT_EQ(tip.ns, kTipNamespace);
  EXPECT_EQ(Eigen::Vector3d(tip.pose.position.x, tip.pose.position.y, tip.pose.position.z), shape.tipPosition());
  EXPECT_GT(tip.scale.x, model.geometry.tip_diameter);
  EXPECT_GT(tip.color.g, tip.color.r);  // converged: green
}

TEST_F(Fixture, TubeFollowsTheTaperedRod) {
  RodMarkerOptions o;
  o.tube_sides = 8;
  const Marker tube = makeRodMarkers(shape, model, true, header, o).markers[0];
  // Every mantle vertex lies on the ring of its node: at the section's radius from p(s_k), in the section plane.
  const std::size_t nodes = shape.p.size();
  const std::size_t mantle = 6 * 8 * (nodes - 1);
  for (std::size_t v = 0; v < mantle; ++v) {
    const Eigen::Vector3d x = vec(tube.points[v]);
    double best = 1e9;
    for (std::size_t k = 0; k < nodes; ++k) {
      const Eigen::Vector3d d = x - shape.p[k];
      const double radius =
          0.5 * (model.geometry.base_diameter +
                 (model.geometry.tip_diameter - model.geometry.base_diameter) * shape.s[k] / model.geometry.length);
      const double off_plane = std::abs(d.dot(shape.R[k].col(2)));
      best = std::min(best, std::abs(d.norm() - radius) + off_plane);
    }
    EXPECT_LT(best, 1e-12) << "vertex " << v;
  }
  // The base is 3x as wide as the tip.
  const double base_radius = (vec(tube.points[0]) - shape.p[0]).norm();
  EXPECT_NEAR(base_radius, 0.030, 1e-12);
  // Shading: colours vary around the tube and stay within the base colour.
  float lo = 1.0f, hi = 0.0f;
  for (const auto& c : tube.colors) {
    lo = std::min(lo, c.r);
    hi = std::max(hi, c.r);
    EXPECT_LE(c.r, o.tube_rgba[0] + 1e-6f);
    EXPECT_EQ(c.a, o.tube_rgba[3]);
  }
  EXPECT_LT(lo, hi - 0.2f);
}

TEST_F(Fixture, MantleTrianglesFaceOutwards) {
  const Marker tube = makeRodMarkers(shape, model, true, header).markers[0];
  const std::size_t mantle = 6 * 16 * (shape.p.size() - 1);
  for (std::size_t t = 0; t < mantle; t += 3) {
    const Eigen::Vector3d a = vec(tube.points[t]), b = vec(tube.points[t + 1]), c = vec(tube.points[t + 2]);
    const Eigen::Vector3d n = (b - a).cross(c - a);
    // Outward: away from the nearest backbone node.
    std::size_t nearest = 0;
    for (std::size_t k = 1; k < shape.p.size(); ++k) {
      if ((shape.p[k] - a).norm() < (shape.p[nearest] - a).norm()) nearest = k;
    }
    EXPECT_GT(n.dot((a + b + c) / 3.0 - shape.p[nearest]), 0.0) << "triangle " << t / 3;
  }
}

TEST_F(Fixture, FailedSolveTurnsTheTipRed) {
  const Marker tip = makeRodMarkers(shape, model, false, header).markers.back();
  EXPECT_GT(tip.color.r, tip.color.g);
}

TEST(RodMarkers, EmptyShapeGivesEmptyGeometry) {
  RodSolution empty;
  std_msgs::Header header;
  const visualization_msgs::MarkerArray array = makeRodMarkers(empty, LimbModel{}, false, header);
  ASSERT_EQ(array.markers.size(), 6u);
  EXPECT_TRUE(array.markers[0].points.empty());
  EXPECT_TRUE(array.markers[1].points.empty());
}
