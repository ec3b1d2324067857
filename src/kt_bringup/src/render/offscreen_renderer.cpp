#include "offscreen_renderer.hpp"

#include <GL/gl.h>
#include <GL/osmesa.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_bringup::render {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxSize = 8192;

using kt_common::Image;
using kt_common::Rgb;

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }
bool finite(const Rgba& c) {
  return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b) && std::isfinite(c.a);
}
bool opaque(const Rgba& c) { return c.a >= 0.999f; }

bool valid(const Triangle& t) {
  for (int k = 0; k < 3; ++k) {
    if (!finite(t.vertex[k]) || !finite(t.normal[k]) || !finite(t.colour[k])) return false;
  }
  return true;
}
bool valid(const Line& l) {
  return finite(l.a) && finite(l.b) && finite(l.colour_a) && finite(l.colour_b) && std::isfinite(l.width);
}
bool valid(const Sphere& s) {
  return finite(s.centre) && s.axes.allFinite() && std::abs(s.axes.determinant()) > 1e-18 && finite(s.colour);
}

void colour(const Rgba& c) { glColor4f(c.r, c.g, c.b, c.a); }

// Unit sphere as triangles (latitude-longitude): vertex == normal.
std::vector<Eigen::Vector3d> unitSphere(int slices, int stacks) {
  auto at = [&](int i, int j) {
    const double theta = kPi * j / stacks, phi = 2.0 * kPi * i / slices;
    return Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
  };
  std::vector<Eigen::Vector3d> v;
  for (int j = 0; j < stacks; ++j) {
    for (int i = 0; i < slices; ++i) {
      // Counter-clockwise seen from outside: two-sided lighting takes the winding for the side it lights.
      for (const auto& [di, dj] : {std::pair{0, 0}, {0, 1}, {1, 1}, {0, 0}, {1, 1}, {1, 0}}) {
        v.push_back(at(i + di, j + dj));
      }
    }
  }
  return v;
}

}  // namespace

void validate(const Camera& c) {
  if (!finite(c.eye) || !finite(c.target) || !finite(c.up)) throw std::invalid_argument("camera: non-finite vector");
  const Eigen::Vector3d view = c.target - c.eye;
  if (view.norm() < 1e-9) throw std::invalid_argument("camera: eye and target coincide");
  if (view.normalized().cross(c.up).norm() < 1e-6 * c.up.norm() || c.up.norm() < 1e-12) {
    throw std::invalid_argument("camera: up is zero or along the view direction");
  }
  if (!(c.fov_deg > 0.0 && c.fov_deg < 180.0)) throw std::invalid_argument("camera: fov_deg must lie in (0, 180)");
  if (c.width < 1 || c.height < 1 || c.width > kMaxSize || c.height > kMaxSize) {
    throw std::invalid_argument("camera: width and height must lie in 1.." + std::to_string(kMaxSize));
  }
  if (!(c.near > 0.0 && c.far > c.near)) throw std::invalid_argument("camera: need 0 < near < far");
}

Eigen::Matrix4d viewMatrix(const Camera& c) {
  const Eigen::Vector3d back = (c.eye - c.target).normalized();  // the camera's +z
  const Eigen::Vector3d right = c.up.cross(back).normalized();
  const Eigen::Vector3d up = back.cross(right);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = right.transpose();
  m.block<1, 3>(1, 0) = up.transpose();
  m.block<1, 3>(2, 0) = back.transpose();
  m.block<3, 1>(0, 3) = -m.block<3, 3>(0, 0) * c.eye;
  return m;
}

Eigen::Matrix4d projectionMatrix(const Camera& c) {
  const double f = 1.0 / std::tan(0.5 * c.fov_deg * kPi / 180.0);
  const double aspect = static_cast<double>(c.width) / c.height;
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = f / aspect;
  m(1, 1) = f;
  m(2, 2) = (c.far + c.near) / (c.near - c.far);
  m(2, 3) = 2.0 * c.far * c.near / (c.near - c.far);
  m(3, 2) = -1.0;
  return m;
}

std::optional<Eigen::Vector2d> project(const Camera& c, const Eigen::Vector3d& p) {
  const Eigen::Vector4d clip = projectionMatrix(c) * viewMatrix(c) * p.homogeneous();
  if (!(clip.w() > 0.0) || std::abs(clip.z()) > clip.w()) return std::nullopt;
  const double x = clip.x() / clip.w(), y = clip.y() / clip.w();
  return Eigen::Vector2d(0.5 * (x + 1.0) * c.width - 0.5, 0.5 * (1.0 - y) * c.height - 0.5);
}

namespace {

// The render's steps, in the order render() takes them.

// A cleared colour and depth buffer of w x h pixels and the fixed state of every frame.
void clearFrame(const Rgb& background, int w, int h) {
  glViewport(0, 0, w, h);
  glClearColor(background.r / 255.0f, background.g / 255.0f, background.b / 255.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_CULL_FACE);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
}

// The camera's projection and view, and a light just above-left of the eye, fixed to the camera, so that whatever
// faces the camera is lit.
void loadCameraAndLight(const Camera& camera, const RenderOptions& options) {
  glMatrixMode(GL_PROJECTION);
  const Eigen::Matrix4d projection = projectionMatrix(camera);
  glLoadMatrixd(projection.data());
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  const GLfloat light_position[] = {-0.3f, 0.5f, 1.0f, 0.0f};
  const GLfloat ambient[] = {float(options.ambient), float(options.ambient), float(options.ambient), 1.0f};
  const GLfloat diffuse[] = {float(options.diffuse), float(options.diffuse), float(options.diffuse), 1.0f};
  const GLfloat none[] = {0.0f, 0.0f, 0.0f, 1.0f};
  glLightfv(GL_LIGHT0, GL_POSITION, light_position);
  glLightfv(GL_LIGHT0, GL_AMBIENT, ambient);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
  glLightfv(GL_LIGHT0, GL_SPECULAR, none);
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, none);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
  glEnable(GL_LIGHT0);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  glEnable(GL_COLOR_MATERIAL);
  glEnable(GL_NORMALIZE);
  const Eigen::Matrix4d view = viewMatrix(camera);
  glLoadMatrixd(view.data());
}

enum Layer { kOpaque = 0, kTranslucent = 1 };

// The scene's surfaces by layer, in the scene's order.
struct Layers {
  std::vector<const Triangle*> triangles[2];
  std::vector<const Sphere*> spheres[2];
};

// The valid triangles and spheres of the scene by opacity; `skipped` counts the others.
Layers sortByOpacity(const Scene& scene, std::size_t& skipped) {
  Layers layers;
  for (const Triangle& t : scene.triangles) {
    if (!valid(t)) {
      ++skipped;
      continue;
    }
    layers.triangles[opaque(t.colour[0]) && opaque(t.colour[1]) && opaque(t.colour[2]) ? kOpaque : kTranslucent]
        .push_back(&t);
  }
  for (const Sphere& s : scene.spheres) {
    if (!valid(s)) {
      ++skipped;
      continue;
    }
    layers.spheres[opaque(s.colour) ? kOpaque : kTranslucent].push_back(&s);
  }
  return layers;
}

// The triangles, then the spheres (`unit_sphere` mapped by each sphere's axes and centre), of one layer.
void drawSurfaces(const Layers& layers, Layer layer, const std::vector<Eigen::Vector3d>& unit_sphere) {
  glBegin(GL_TRIANGLES);
  for (const Triangle* t : layers.triangles[layer]) {
    for (int k = 0; k < 3; ++k) {
      colour(t->colour[k]);
      glNormal3dv(t->normal[k].data());
      glVertex3dv(t->vertex[k].data());
    }
  }
  glEnd();
  for (const Sphere* s : layers.spheres[layer]) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.block<3, 3>(0, 0) = s->axes;
    m.block<3, 1>(0, 3) = s->centre;
    glPushMatrix();
    glMultMatrixd(m.data());
    colour(s->colour);
    glBegin(GL_TRIANGLES);
    for (const Eigen::Vector3d& v : unit_sphere) {
      glNormal3dv(v.data());
      glVertex3dv(v.data());
    }
    glEnd();
    glPopMatrix();
  }
}

// The valid lines, each `width` metres wide at the target's distance (at least min_px pixels, at most what the GL
// draws) in a frame h pixels high; returns how many were skipped as invalid.
std::size_t drawLines(const std::vector<Line>& lines, const Camera& camera, double min_px, int h) {
  GLfloat line_range[2] = {1.0f, 1.0f};
  glGetFloatv(GL_ALIASED_LINE_WIDTH_RANGE, line_range);
  const double pixels_per_metre =
      h / (2.0 * (camera.target - camera.eye).norm() * std::tan(0.5 * camera.fov_deg * kPi / 180.0));
  std::size_t skipped = 0;
  for (const Line& l : lines) {
    if (!valid(l)) {
      ++skipped;
      continue;
    }
    glLineWidth(static_cast<GLfloat>(std::clamp(l.width * pixels_per_metre, min_px, double(line_range[1]))));
    glBegin(GL_LINES);
    colour(l.colour_a);
    glVertex3dv(l.a.data());
    colour(l.colour_b);
    glVertex3dv(l.b.data());
    glEnd();
  }
  return skipped;
}

// The width x height image of an RGBA frame ss times larger: the average of each ss x ss block; OSMesa's rows run
// bottom to top.
Image downsample(const std::vector<uint8_t>& px, int width, int height, int ss, const Rgb& background) {
  const int w = width * ss, h = height * ss, n = ss * ss;
  Image image(width, height, background);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      int sum[3] = {0, 0, 0};
      for (int dy = 0; dy < ss; ++dy) {
        const std::size_t row = static_cast<std::size_t>(h - 1 - (y * ss + dy)) * w;
        for (int dx = 0; dx < ss; ++dx) {
          const std::size_t i = 4 * (row + x * ss + dx);
          for (int c = 0; c < 3; ++c) sum[c] += px[i + c];
        }
      }
      image.set(x, y, Rgb{uint8_t((sum[0] + n / 2) / n), uint8_t((sum[1] + n / 2) / n), uint8_t((sum[2] + n / 2) / n)});
    }
  }
  return image;
}

}  // namespace

struct OffscreenRenderer::Context {
  OSMesaContext gl = nullptr;
  std::vector<Eigen::Vector3d> sphere = unitSphere(32, 20);
  std::vector<uint8_t> buffer;  // RGBA, bottom row first
};

OffscreenRenderer::OffscreenRenderer(const RenderOptions& options) : options_(options), context_(new Context) {
  if (options_.supersample < 1 || options_.supersample > 4) {
    throw std::invalid_argument("render options: supersample must lie in 1..4");
  }
  context_->gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!context_->gl) {
    throw std::runtime_error(
        "OSMesa could not create an RGBA context with a 24-bit depth buffer (is libosmesa6 installed and "
        "working? try LIBGL_DEBUG=verbose)");
  }
}

OffscreenRenderer::~OffscreenRenderer() { OSMesaDestroyContext(context_->gl); }

Image OffscreenRenderer::render(const Scene& scene, const Camera& camera) {
  validate(camera);
  const int ss = options_.supersample, w = camera.width * ss, h = camera.height * ss;
  context_->buffer.assign(static_cast<std::size_t>(w) * h * 4, 0);
  if (!OSMesaMakeCurrent(context_->gl, context_->buffer.data(), GL_UNSIGNED_BYTE, w, h)) {
    throw std::runtime_error("OSMesa could not draw a " + std::to_string(w) + " x " + std::to_string(h) + " image");
  }
  skipped_ = 0;
  clearFrame(options_.background, w, h);
  loadCameraAndLight(camera, options_);
  const Layers layers = sortByOpacity(scene, skipped_);

  glEnable(GL_LIGHTING);
  glDisable(GL_BLEND);
  drawSurfaces(layers, kOpaque, context_->sphere);

  glDisable(GL_LIGHTING);
  glEnable(GL_BLEND);
  skipped_ += drawLines(scene.lines, camera, options_.min_line_px * ss, h);

  // Translucent surfaces: a depth-only pass first, so that only their nearest surface is blended (no sorting).
  glEnable(GL_LIGHTING);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  drawSurfaces(layers, kTranslucent, context_->sphere);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_FALSE);
  drawSurfaces(layers, kTranslucent, context_->sphere);
  glDepthMask(GL_TRUE);
  glFinish();
  return downsample(context_->buffer, camera.width, camera.height, ss, options_.background);
}

}  // namespace kt_bringup::render
