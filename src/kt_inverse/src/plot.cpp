// The raster, its primitives, PNG input/output and the colour map of kt_inverse/plot.hpp.
#include "kt_inverse/plot.hpp"

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "output_file.hpp"
#include "plot_internal.hpp"

namespace kt_inverse::plot {
namespace {

double clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

double distanceToSegment(double px, double py, double x0, double y0, double x1, double y1) {
  const double dx = x1 - x0, dy = y1 - y0;
  const double len2 = dx * dx + dy * dy;
  const double t = len2 > 0.0 ? clamp01(((px - x0) * dx + (py - y0) * dy) / len2) : 0.0;
  return std::hypot(px - (x0 + t * dx), py - (y0 + t * dy));
}

uint8_t mix(uint8_t from, uint8_t to, double alpha) {
  return static_cast<uint8_t>(std::lround(from + (to - from) * alpha));
}

}  // namespace

Image::Image(int width, int height, Rgb background) : width_(width), height_(height) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("plot::Image: non-positive size");
  rgb_.resize(static_cast<size_t>(width) * height * 3);
  for (size_t i = 0; i < rgb_.size(); i += 3) {
    rgb_[i] = background.r;
    rgb_[i + 1] = background.g;
    rgb_[i + 2] = background.b;
  }
  resetClip();
}

Rgb Image::pixel(int x, int y) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) throw std::out_of_range("plot::Image::pixel outside the image");
  const size_t i = (static_cast<size_t>(y) * width_ + x) * 3;
  return {rgb_[i], rgb_[i + 1], rgb_[i + 2]};
}

void Image::setClip(int x0, int y0, int x1, int y1) {
  clip_x0_ = std::max(0, x0);
  clip_y0_ = std::max(0, y0);
  clip_x1_ = std::min(width_ - 1, x1);
  clip_y1_ = std::min(height_ - 1, y1);
}

void Image::resetClip() { setClip(0, 0, width_ - 1, height_ - 1); }

void Image::set(int x, int y, Rgb c) {
  if (!inClip(x, y)) return;
  const size_t i = (static_cast<size_t>(y) * width_ + x) * 3;
  rgb_[i] = c.r;
  rgb_[i + 1] = c.g;
  rgb_[i + 2] = c.b;
}

void Image::blend(int x, int y, Rgb c, double alpha) {
  if (!inClip(x, y) || alpha <= 0.0) return;
  if (alpha >= 1.0) return set(x, y, c);
  const Rgb old = pixel(x, y);
  set(x, y, {mix(old.r, c.r, alpha), mix(old.g, c.g, alpha), mix(old.b, c.b, alpha)});
}

void Image::fillRect(int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = std::max(y0, clip_y0_); y <= std::min(y1, clip_y1_); ++y) {
    for (int x = std::max(x0, clip_x0_); x <= std::min(x1, clip_x1_); ++x) set(x, y, c);
  }
}

void Image::rect(int x0, int y0, int x1, int y1, Rgb c) {
  fillRect(x0, y0, x1, y0, c);
  fillRect(x0, y1, x1, y1, c);
  fillRect(x0, y0, x0, y1, c);
  fillRect(x1, y0, x1, y1, c);
}

template <class Coverage>
void Image::paint(double x0, double y0, double x1, double y1, Rgb c, Coverage coverage) {
  // Data mapped from an overflowing range can land on NaN or infinity: nothing to draw there.
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
  const int ix0 = std::max(clip_x0_, static_cast<int>(std::floor(std::max(x0, -1.0))));
  const int iy0 = std::max(clip_y0_, static_cast<int>(std::floor(std::max(y0, -1.0))));
  const int ix1 = std::min(clip_x1_, static_cast<int>(std::ceil(std::min(x1, double(width_)))));
  const int iy1 = std::min(clip_y1_, static_cast<int>(std::ceil(std::min(y1, double(height_)))));
  for (int y = iy0; y <= iy1; ++y) {
    for (int x = ix0; x <= ix1; ++x) blend(x, y, c, coverage(double(x), double(y)));
  }
}

void Image::line(double x0, double y0, double x1, double y1, Rgb c, double thickness) {
  const double half = thickness / 2.0 + 0.5;
  paint(std::min(x0, x1) - half, std::min(y0, y1) - half, std::max(x0, x1) + half, std::max(y0, y1) + half, c,
        [&](double px, double py) { return clamp01(half - distanceToSegment(px, py, x0, y0, x1, y1)); });
}

void Image::fillCircle(double cx, double cy, double radius, Rgb c) {
  const double reach = radius + 0.5;
  paint(cx - reach, cy - reach, cx + reach, cy + reach, c,
        [&](double px, double py) { return clamp01(reach - std::hypot(px - cx, py - cy)); });
}

void Image::circle(double cx, double cy, double radius, Rgb c, double thickness) {
  const double half = thickness / 2.0 + 0.5;
  const double reach = radius + half;
  paint(cx - reach, cy - reach, cx + reach, cy + reach, c,
        [&](double px, double py) { return clamp01(half - std::abs(std::hypot(px - cx, py - cy) - radius)); });
}

namespace {

// Calls ink(cell, gx, gy) for every set pixel of the glyphs of s: cell = character index, (gx, gy) in its 8x8 cell.
template <typename Ink>
void forEachGlyphPixel(const std::string& s, Ink ink) {
  int cell = 0;
  for (const uint32_t cp : detail::decodeUtf8(s)) {
    const uint8_t* rows = detail::glyph(cp);
    for (int gy = 0; gy < 8; ++gy)
      for (int gx = 0; gx < 8; ++gx)
        if (rows[gy] >> gx & 1) ink(cell, gx, gy);
    ++cell;
  }
}

}  // namespace

void Image::text(int x, int y, const std::string& s, Rgb c, int scale) {
  forEachGlyphPixel(s, [&](int cell, int gx, int gy) {
    const int px = x + (cell * 8 + gx) * scale, py = y + gy * scale;
    fillRect(px, py, px + scale - 1, py + scale - 1, c);
  });
}

void Image::textUp(int x, int y, const std::string& s, Rgb c, int scale) {
  forEachGlyphPixel(s, [&](int cell, int gx, int gy) {
    // The glyph's top faces left and its advance runs upwards.
    const int px = x + gy * scale, py = y - (cell * 8 + gx + 1) * scale + 1;
    fillRect(px, py, px + scale - 1, py + scale - 1, c);
  });
}

int Image::textWidth(const std::string& s, int scale) {
  return static_cast<int>(detail::decodeUtf8(s).size()) * 8 * scale;
}

std::string encodePng(const Image& image) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width());
  png.height = static_cast<png_uint_32>(image.height());
  png.format = PNG_FORMAT_RGB;
  // The first call measures, the second writes into a buffer of that size.
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, image.rgb().data(), 0, nullptr)) {
    throw std::runtime_error(std::string("cannot encode PNG: ") + png.message);
  }
  std::string bytes(size, '\0');
  if (!png_image_write_to_memory(&png, bytes.data(), &size, 0, image.rgb().data(), 0, nullptr)) {
    throw std::runtime_error(std::string("cannot encode PNG: ") + png.message);
  }
  bytes.resize(size);
  return bytes;
}

void writePng(const Image& image, const std::string& path) {
  kt_cosserat_sim::cli::writeOutputBytes({path, /*force=*/true, {}, /*create_folders=*/false}, encodePng(image));
}

Image readPng(const std::string& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    throw std::runtime_error("cannot read PNG " + path + ": " + png.message);
  }
  png.format = PNG_FORMAT_RGB;
  std::vector<uint8_t> buffer(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, buffer.data(), 0, nullptr)) {
    const std::string why = png.message;
    png_image_free(&png);
    throw std::runtime_error("cannot read PNG " + path + ": " + why);
  }
  Image image(static_cast<int>(png.width), static_cast<int>(png.height));
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const size_t i = (static_cast<size_t>(y) * image.width() + x) * 3;
      image.set(x, y, {buffer[i], buffer[i + 1], buffer[i + 2]});
    }
  }
  return image;
}

Rgb viridis(double t) {
  // matplotlib's viridis sampled at nine equally spaced points.
  static constexpr std::array<Rgb, 9> kStops = {{{68, 1, 84},
                                                 {72, 40, 120},
                                                 {59, 82, 139},
                                                 {44, 114, 142},
                                                 {33, 145, 140},
                                                 {40, 174, 128},
                                                 {94, 201, 98},
                                                 {173, 220, 48},
                                                 {253, 231, 37}}};
  const double u = (std::isnan(t) ? 0.0 : clamp01(t)) * (kStops.size() - 1);
  const size_t i = std::min(static_cast<size_t>(u), kStops.size() - 2);
  const double f = u - i;
  const Rgb a = kStops[i], b = kStops[i + 1];
  return {mix(a.r, b.r, f), mix(a.g, b.g, f), mix(a.b, b.b, f)};
}

}  // namespace kt_inverse::plot
