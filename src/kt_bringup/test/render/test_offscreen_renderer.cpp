// The off-screen renderer draws real pictures: solved rods (kt_cosserat_model) appear where their backbone projects,
// the background elsewhere; a bent and a straight rod differ; the camera moves the picture. With
// KT_RENDER_PNG_DIR set, the pictures are also written there to be looked at.
#include "image_difference.hpp"
#include "offscreen_renderer.hpp"

#include <kt_cosserat_sim/forward_solver.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>

using namespace kt_bringup::render;
using kt_common::Image;
using kt_common::Rgb;
namespace ks = kt_cosserat_sim;

namespace {

constexpr double kPi = 3.14159265358979323846;
const Rgb kBackground = RenderOptions{}.background;

ks::RodSolution solve(const ks::Tensions& t) {
  const ks::RodSolution s = ks::makeForwardSolver(ks::LimbModel{}, ks::SolverOptions{})->solve(t);
  EXPECT_TRUE(s.converged) << s.message;
  return s;
}

// The rod as rviz shows it: the tapered tube (orange), the four tendons, the tip ball (green).
Scene rodScene(const ks::RodSolution& rod, const ks::LimbGeometry& g = {}) {
  Scene scene;
  const Rgba orange{0.93f, 0.62f, 0.45f, 1.0f};
  const int sides = 16;
  auto ring = [&](std::size_t k, int j) {
    const double radius = 0.5 * (g.base_diameter + (g.tip_diameter - g.base_diameter) * rod.s[k] / g.length);
    const double a = 2.0 * kPi * j / sides;
    const Eigen::Vector3d radial = std::cos(a) * rod.R[k].col(0) + std::sin(a) * rod.R[k].col(1);
    return std::pair{Eigen::Vector3d(rod.p[k] + radius * radial), radial};
  };
  for (std::size_t k = 0; k + 1 < rod.p.size(); ++k) {
    for (int j = 0; j < sides; ++j) {
      const auto a = ring(k, j), b = ring(k, j + 1), c = ring(k + 1, j), d = ring(k + 1, j + 1);
      scene.triangles.push_back(
          {{a.first, b.first, d.first}, {a.second, b.second, d.second}, {orange, orange, orange}});
      scene.triangles.push_back(
          {{a.first, d.first, c.first}, {a.second, d.second, c.second}, {orange, orange, orange}});
    }
  }
  for (const auto& path : rod.tendon_paths) {
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      scene.lines.push_back({path[k], path[k + 1], {0.9f, 0.1f, 0.1f, 1}, {0.9f, 0.1f, 0.1f, 1}, 0.0015});
    }
  }
  scene.spheres.push_back({rod.tipPosition(), Eigen::Matrix3d::Identity() * 0.014, {0.2f, 0.85f, 0.3f, 1}});
  return scene;
}

bool isBackground(Rgb c) {
  return std::abs(c.r - kBackground.r) < 8 && std::abs(c.g - kBackground.g) < 8 && std::abs(c.b - kBackground.b) < 8;
}
bool isOrange(Rgb c) { return c.r > c.b + 40 && c.r > 80; }

Rgb at(const Image& image, const Eigen::Vector2d& px) {
  return image.pixel(static_cast<int>(std::lround(px.x())), static_cast<int>(std::lround(px.y())));
}

void maybeWrite(const Image& image, const std::string& name) {
  if (const char* dir = std::getenv("KT_RENDER_PNG_DIR")) kt_common::writePng(image, std::string(dir) + "/" + name);
}

// Backbone nodes, skipping those next to the base (hidden in the picture by nothing, but the base cap is flat).
void expectRodAlongBackbone(const Image& image, const Camera& camera, const ks::RodSolution& rod) {
  for (std::size_t k = 2; k + 2 < rod.p.size(); k += 4) {
    const auto px = project(camera, rod.p[k]);
    ASSERT_TRUE(px) << "node " << k;
    EXPECT_TRUE(isOrange(at(image, *px))) << "node " << k << " at " << px->transpose();
  }
}

class RendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    straight_ = new ks::RodSolution(solve(ks::Tensions::Zero()));
    bent_ = new ks::RodSolution(solve(ks::Tensions(6.0, 0.0, 0.0, 0.0)));
  }
  static void TearDownTestSuite() {
    delete straight_;
    delete bent_;
  }
  static ks::RodSolution* straight_;
  static ks::RodSolution* bent_;
  OffscreenRenderer renderer_;
  Camera camera_;
};
ks::RodSolution* RendererTest::straight_ = nullptr;
ks::RodSolution* RendererTest::bent_ = nullptr;

TEST_F(RendererTest, RodPixelsLieOnTheProjectedBackboneAndBackgroundElsewhere) {
  const Image straight = renderer_.render(rodScene(*straight_), camera_);
  const Image bent = renderer_.render(rodScene(*bent_), camera_);
  maybeWrite(straight, "straight.png");
  maybeWrite(bent, "bent.png");
  EXPECT_EQ(renderer_.skipped(), 0u);
  expectRodAlongBackbone(straight, camera_, *straight_);
  expectRodAlongBackbone(bent, camera_, *bent_);
  // Where one shape's distal half is, the other has left at least 8 cm away: background there.
  std::size_t checked = 0;
  for (std::size_t k = bent_->p.size() / 2; k + 2 < bent_->p.size(); ++k) {
    if ((straight_->p[k] - bent_->p[k]).norm() < 0.08) continue;
    EXPECT_TRUE(isBackground(at(bent, *project(camera_, straight_->p[k])))) << "node " << k;
    EXPECT_TRUE(isBackground(at(straight, *project(camera_, bent_->p[k])))) << "node " << k;
    ++checked;
  }
  EXPECT_GT(checked, 5u);
  for (const auto& [x, y] : {std::pair{0, 0}, {camera_.width - 1, 0}, {0, camera_.height - 1}}) {
    EXPECT_TRUE(isBackground(straight.pixel(x, y)));
  }
  EXPECT_GT(differingShare(straight, bent), 0.02);
}

TEST_F(RendererTest, TheCameraMovesThePicture) {
  camera_.width = 400;
  camera_.height = 500;
  Camera moved = camera_;
  moved.eye = Eigen::Vector3d(0.3, 0.0, 1.6);  // straight from +z: the y bend lies in the picture plane
  const Image before = renderer_.render(rodScene(*bent_), camera_);
  const Image after = renderer_.render(rodScene(*bent_), moved);
  maybeWrite(after, "bent_from_z.png");
  ASSERT_EQ(after.width(), 400);
  ASSERT_EQ(after.height(), 500);
  expectRodAlongBackbone(after, moved, *bent_);
  EXPECT_GT(differingShare(before, after), 0.02);
}

TEST_F(RendererTest, AnEmptySceneIsBackgroundOnly) {
  const Image image = renderer_.render(Scene{}, camera_);
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) ASSERT_EQ(image.pixel(x, y), kBackground) << x << ", " << y;
  }
}

TEST_F(RendererTest, NonFinitePrimitivesAreSkippedAndCounted) {
  Scene scene = rodScene(*straight_);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  scene.triangles.front().vertex[1].x() = nan;
  scene.lines.front().b.y() = nan;
  scene.spheres.push_back({Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero(), {}});
  const Image image = renderer_.render(scene, camera_);
  EXPECT_EQ(renderer_.skipped(), 3u);
  expectRodAlongBackbone(image, camera_, *straight_);
}

TEST(Camera, ProjectsTheTargetToTheCentreAndRejectsBadCameras) {
  Camera c;
  const auto centre = project(c, c.target);
  ASSERT_TRUE(centre);
  EXPECT_NEAR(centre->x(), 0.5 * c.width - 0.5, 1e-9);
  EXPECT_NEAR(centre->y(), 0.5 * c.height - 0.5, 1e-9);
  EXPECT_FALSE(project(c, c.eye + (c.eye - c.target)));  // behind the camera
  // Up (-x of limb_base) points up in the picture.
  EXPECT_LT(project(c, c.target + 0.1 * c.up.normalized())->y(), centre->y());
  for (auto bad :
       {+[](Camera& k) { k.eye = k.target; }, +[](Camera& k) { k.up = k.target - k.eye; },
        +[](Camera& k) { k.fov_deg = 0.0; }, +[](Camera& k) { k.width = 0; }, +[](Camera& k) { k.near = -1.0; }}) {
    Camera k;
    bad(k);
    EXPECT_THROW(validate(k), std::invalid_argument);
  }
}

}  // namespace
