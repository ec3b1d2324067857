// MarkerStore keeps markers by (ns, id) as rviz does and converts them to the Scene; bad markers are counted.
// Message types only: no ROS master. With KT_RENDER_PNG_DIR set, the rendered goal and trail are written there.
#include "marker_conversion.hpp"
#include "offscreen_renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>

using namespace kt_bringup::render;
using visualization_msgs::Marker;
using visualization_msgs::MarkerArray;

namespace {

geometry_msgs::Point pt(double x, double y, double z) {
  geometry_msgs::Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

Marker marker(const std::string& ns, int id, int type, const std::string& frame = "limb_base") {
  Marker m;
  m.header.frame_id = frame;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 0.02;
  m.color.r = 0.2f;
  m.color.g = 0.4f;
  m.color.b = 0.6f;
  m.color.a = 1.0f;
  return m;
}

Marker strip(const std::string& ns, int id, std::vector<geometry_msgs::Point> points) {
  Marker m = marker(ns, id, Marker::LINE_STRIP);
  m.points = std::move(points);
  m.scale.x = 0.002;
  return m;
}

Marker action(const std::string& ns, int id, int what) {
  Marker m = marker(ns, id, Marker::SPHERE);
  m.action = what;
  return m;
}

TEST(MarkerStore, AddModifyDeleteDeleteAllByNamespaceAndId) {
  MarkerStore store("limb_base");
  MarkerArray array;
  array.markers = {marker("goal", 0, Marker::SPHERE), strip("tip_trail", 0, {pt(0, 0, 0), pt(0.1, 0, 0)}),
                   marker("goal", 1, Marker::SPHERE)};
  store.apply(array);
  EXPECT_EQ(store.size(), 3u);
  EXPECT_EQ(store.scene().spheres.size(), 2u);
  EXPECT_EQ(store.scene().lines.size(), 1u);

  // Same (ns, id): replaced, not added.
  store.apply(strip("tip_trail", 0, {pt(0, 0, 0), pt(0.1, 0, 0), pt(0.2, 0.1, 0)}));
  EXPECT_EQ(store.size(), 3u);
  EXPECT_EQ(store.scene().lines.size(), 2u);
  // Same id, other namespace: a marker of its own.
  store.apply(marker("other", 0, Marker::SPHERE));
  EXPECT_EQ(store.size(), 4u);

  store.apply(action("goal", 1, Marker::DELETE));
  EXPECT_FALSE(store.contains("goal", 1));
  EXPECT_TRUE(store.contains("goal", 0));
  store.apply(action("goal", 7, Marker::DELETE));  // deleting what is not there is fine
  EXPECT_EQ(store.size(), 3u);

  MarkerArray reset;
  reset.markers = {action("", 0, Marker::DELETEALL), marker("goal", 2, Marker::SPHERE)};
  store.apply(reset);
  EXPECT_EQ(store.size(), 1u);
  EXPECT_TRUE(store.contains("goal", 2));
  EXPECT_EQ(store.counts().total(), 0u);
}

TEST(MarkerStore, OtherFramesAreSkippedAndCounted) {
  MarkerStore store("/limb_base");
  store.apply(marker("a", 0, Marker::SPHERE, "limb_base"));
  store.apply(marker("b", 0, Marker::SPHERE, "/limb_base"));  // the leading slash of ROS 1 names is ignored
  store.apply(marker("c", 0, Marker::SPHERE, "world"));
  store.apply(marker("d", 0, Marker::SPHERE, ""));
  EXPECT_EQ(store.size(), 2u);
  EXPECT_EQ(store.counts().wrong_frame, 2u);
  // A marker that moves to another frame is no longer shown.
  store.apply(marker("a", 0, Marker::SPHERE, "world"));
  EXPECT_FALSE(store.contains("a", 0));
  EXPECT_EQ(store.counts().wrong_frame, 3u);
}

TEST(MarkerStore, BadMarkersAreSkippedAndCounted) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  MarkerStore store("limb_base");
  store.apply(marker("text", 0, Marker::TEXT_VIEW_FACING));
  store.apply(marker("mesh", 0, Marker::MESH_RESOURCE));
  store.apply(marker("unknown", 0, 42));
  Marker odd_action = marker("x", 0, Marker::SPHERE);
  odd_action.action = 9;
  store.apply(odd_action);
  EXPECT_EQ(store.counts().unsupported, 4u);

  Marker flat = marker("flat", 0, Marker::CUBE);
  flat.scale.z = 0.0;
  Marker nan_pose = marker("nan_pose", 0, Marker::SPHERE);
  nan_pose.pose.position.x = nan;
  Marker no_width = strip("no_width", 0, {pt(0, 0, 0), pt(1, 0, 0)});
  no_width.scale.x = 0.0;
  for (const Marker& m : {flat, nan_pose, no_width}) store.apply(m);
  EXPECT_EQ(store.size(), 0u);
  EXPECT_EQ(store.counts().invalid, 3u);

  // A NaN point drops itself and breaks the strip there; the rest stays.
  store.apply(strip("trail", 0, {pt(0, 0, 0), pt(0.1, 0, 0), pt(nan, 0, 0), pt(0.2, 0, 0), pt(0.3, 0, 0)}));
  EXPECT_EQ(store.scene().lines.size(), 2u);
  EXPECT_EQ(store.counts().invalid, 4u);
  Scene scene = store.scene();
  for (const Line& l : scene.lines) EXPECT_TRUE(l.a.allFinite() && l.b.allFinite());
}

TEST(MarkerStore, AnAllZeroQuaternionIsTheIdentity) {
  MarkerStore store("limb_base");
  Marker m = marker("goal", 0, Marker::SPHERE);
  m.pose.orientation.w = 0.0;
  m.pose.position = pt(0.5, 0.1, 0.0);
  store.apply(m);
  ASSERT_EQ(store.scene().spheres.size(), 1u);
  EXPECT_TRUE(store.scene().spheres[0].centre.isApprox(Eigen::Vector3d(0.5, 0.1, 0.0)));
  EXPECT_TRUE(store.scene().spheres[0].axes.isApprox(0.01 * Eigen::Matrix3d::Identity()));
}

TEST(MarkerStore, PoseScaleAndPerPointColoursReachTheScene) {
  MarkerStore store("limb_base", {{"tube", 0.5}});
  Marker tri = marker("tube", 0, Marker::TRIANGLE_LIST);
  tri.points = {pt(0, 0, 0), pt(1, 0, 0), pt(0, 1, 0), pt(0, 0, 0), pt(0, 1, 0), pt(0, 0, 1), pt(5, 5, 5)};
  tri.scale.x = tri.scale.y = tri.scale.z = 2.0;
  tri.pose.position = pt(0.1, 0.0, 0.0);
  tri.pose.orientation.w = std::sqrt(0.5);  // 90 degrees about z: x -> y
  tri.pose.orientation.z = std::sqrt(0.5);
  for (std::size_t i = 0; i < tri.points.size(); ++i) {
    std_msgs::ColorRGBA c;
    c.r = 0.1f * i;
    c.a = 1.0f;
    tri.colors.push_back(c);
  }
  store.apply(tri);
  const Scene scene = store.scene();
  ASSERT_EQ(scene.triangles.size(), 2u);
  EXPECT_EQ(store.counts().invalid, 1u);  // the seventh point is no triangle
  const Triangle& t = scene.triangles[0];
  EXPECT_TRUE(t.vertex[1].isApprox(Eigen::Vector3d(0.1, 2.0, 0.0)));
  EXPECT_TRUE(t.vertex[2].isApprox(Eigen::Vector3d(-1.9, 0.0, 0.0)));
  EXPECT_NEAR(t.normal[0].normalized().z(), 1.0, 1e-12);
  EXPECT_FLOAT_EQ(t.colour[1].r, 0.1f);
  EXPECT_FLOAT_EQ(t.colour[1].a, 0.5f);  // namespace_alpha

  Marker trail = strip("tip_trail", 0, {pt(0, 0, 0), pt(0.1, 0, 0), pt(0.2, 0, 0)});
  std_msgs::ColorRGBA red, blue;
  red.r = blue.b = red.a = blue.a = 1.0f;
  trail.colors = {red, blue, red};
  store.apply(trail);
  const Scene with_trail = store.scene();
  ASSERT_EQ(with_trail.lines.size(), 2u);
  EXPECT_FLOAT_EQ(with_trail.lines[0].colour_a.r, 1.0f);
  EXPECT_FLOAT_EQ(with_trail.lines[0].colour_b.b, 1.0f);
  EXPECT_DOUBLE_EQ(with_trail.lines[0].width, 0.002);
}

TEST(MarkerStore, SolidShapesAndListsBecomeTrianglesAndSpheres) {
  MarkerStore store("limb_base");
  Marker cube = marker("cube", 0, Marker::CUBE);
  cube.scale.x = 0.2;
  cube.pose.position = pt(1.0, 0.0, 0.0);
  store.apply(cube);
  ASSERT_EQ(store.scene().triangles.size(), 12u);
  for (const Triangle& t : store.scene().triangles) {
    for (const Eigen::Vector3d& v : t.vertex) {
      EXPECT_NEAR(std::abs(v.x() - 1.0), 0.1, 1e-12);
      EXPECT_NEAR(std::abs(v.y()), 0.01, 1e-12);
    }
  }
  store.apply(marker("cylinder", 0, Marker::CYLINDER));
  Marker arrow = marker("arrow", 0, Marker::ARROW);
  arrow.points = {pt(0, 0, 0), pt(0, 0, 0.3)};
  store.apply(arrow);
  store.apply(marker("arrow", 1, Marker::ARROW));
  Marker spheres = marker("spheres", 0, Marker::SPHERE_LIST);
  spheres.points = {pt(0, 0, 0), pt(0.1, 0, 0), pt(0.2, 0, 0)};
  store.apply(spheres);
  Marker points = spheres;
  points.ns = "points";
  points.type = Marker::POINTS;
  store.apply(points);
  Marker cubes = spheres;
  cubes.ns = "cubes";
  cubes.type = Marker::CUBE_LIST;
  store.apply(cubes);
  EXPECT_EQ(store.size(), 7u);
  EXPECT_EQ(store.counts().total(), 0u);
  const Scene scene = store.scene();
  EXPECT_EQ(scene.spheres.size(), 6u);
  EXPECT_GT(scene.triangles.size(), 12u + 3 * 12u + 3 * 24u);
}

// The inverse node's markers (goal SPHERE, tip_trail LINE_STRIP) drawn: each where its points project.
TEST(MarkerStore, GoalAndTipTrailAreDrawnWhereTheyProject) {
  MarkerStore store("limb_base");
  Marker goal = marker("goal", 0, Marker::SPHERE);
  goal.pose.position = pt(0.5, -0.1, 0.15);
  goal.scale.x = goal.scale.y = goal.scale.z = 0.04;
  goal.color.r = 0.1f;
  goal.color.g = 0.3f;
  goal.color.b = 1.0f;
  Marker trail = strip("tip_trail", 0, {pt(0.6, 0, 0), pt(0.58, 0.05, 0.05), pt(0.55, 0.1, 0.1), pt(0.5, 0.15, 0.1)});
  trail.scale.x = 0.004;
  trail.color.r = 0.6f;
  trail.color.g = 0.0f;
  trail.color.b = 0.7f;
  store.apply(goal);
  store.apply(trail);
  OffscreenRenderer renderer;
  const Camera camera;
  const kt_common::Image image = renderer.render(store.scene(), camera);
  if (const char* dir = std::getenv("KT_RENDER_PNG_DIR")) {
    kt_common::writePng(image, std::string(dir) + "/goal_and_trail.png");
  }
  auto at = [&](const geometry_msgs::Point& p) {
    const auto px = project(camera, Eigen::Vector3d(p.x, p.y, p.z));
    EXPECT_TRUE(px);
    return image.pixel(static_cast<int>(std::lround(px->x())), static_cast<int>(std::lround(px->y())));
  };
  const kt_common::Rgb centre = at(goal.pose.position);
  EXPECT_GT(centre.b, centre.r + 60) << "the goal is blue";
  EXPECT_GT(centre.b, 200) << "and lit where it faces the camera";
  for (std::size_t i = 0; i < trail.points.size(); ++i) {
    const geometry_msgs::Point mid = i + 1 < trail.points.size() ? pt(0.5 * (trail.points[i].x + trail.points[i + 1].x),
                                                                      0.5 * (trail.points[i].y + trail.points[i + 1].y),
                                                                      0.5 * (trail.points[i].z + trail.points[i + 1].z))
                                                                 : trail.points[i];
    const kt_common::Rgb c = at(mid);
    EXPECT_GT(c.r, c.g + 60) << "the trail is purple at point " << i;
  }
}

}  // namespace
