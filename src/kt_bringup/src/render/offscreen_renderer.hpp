// Off-screen rendering of a Scene to an RGB image with OSMesa (Mesa's software rasteriser): no X server, no GPU.
// The camera maths (view, projection, project) are public so that tests can find where a point must appear.
#pragma once

#include "marker_scene.hpp"

#include <kt_common/png_image.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <optional>

namespace kt_bringup::render {

// A pinhole camera in the scene's frame. The defaults show the whole 0.6 m limb, hanging along +x of limb_base, from
// the side and a little above, diagonally between its y and z bending planes (x points down in the picture).
struct Camera {
  Eigen::Vector3d eye = Eigen::Vector3d(-0.25, 0.95, 1.25);
  Eigen::Vector3d target = Eigen::Vector3d(0.3, 0.0, 0.0);
  Eigen::Vector3d up = Eigen::Vector3d(-1.0, 0.0, 0.0);
  double fov_deg = 26.0;  // vertical field of view
  int width = 800, height = 600;
  double near = 0.01, far = 100.0;  // clipping distances, m
};

// Throws std::invalid_argument naming the first bad field (eye == target, up along the view, fov outside (0, 180),
// size outside 1..8192, near/far not 0 < near < far).
void validate(const Camera& camera);
// Scene frame to camera frame, OpenGL convention (the camera looks along its -z, y up).
Eigen::Matrix4d viewMatrix(const Camera& camera);
// Camera frame to clip coordinates, as gluPerspective.
Eigen::Matrix4d projectionMatrix(const Camera& camera);
// Where `p` appears: pixel coordinates as in kt_common::Image (x right, y down, pixel centres at integers);
// nullopt when p is not between the near and far planes.
std::optional<Eigen::Vector2d> project(const Camera& camera, const Eigen::Vector3d& p);

struct RenderOptions {
  kt_common::Rgb background{244, 244, 240};
  int supersample = 2;   // draws N times larger and averages N x N pixels: smooth edges (OSMesa has no multisampling)
  double ambient = 0.5;  // light that reaches every surface
  double diffuse = 0.6;  // a light near the eye: surfaces facing the camera are brightest
  double min_line_px = 2.0;  // thinner lines (a 1.5 mm tendon seen from 1.7 m) would flicker in and out of view
};

class OffscreenRenderer {
 public:
  // Throws std::runtime_error when OSMesa cannot create a context.
  explicit OffscreenRenderer(const RenderOptions& options = {});
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Opaque primitives first, then translucent ones (only their nearest surface, blended over what lies behind).
  // Throws std::invalid_argument for a bad camera, std::runtime_error when the image is too large for OSMesa.
  kt_common::Image render(const Scene& scene, const Camera& camera);
  // Primitives of the last render skipped for non-finite coordinates or a singular sphere.
  std::size_t skipped() const { return skipped_; }

 private:
  struct Context;
  RenderOptions options_;
  std::unique_ptr<Context> context_;
  std::size_t skipped_ = 0;
};

}  // namespace kt_bringup::render
