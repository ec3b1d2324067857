// An 8-bit RGB image and its PNG file (libpng): what the OSMesa snapshot renderer draws into, writes and its tests
// read back. Pixel coordinates: x to the right, y downwards, pixel (i, j) centred on (i, j). ROS-free.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace kt_common {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
  bool operator!=(const Rgb& o) const { return !(*this == o); }
};

class Image {
 public:
  /// Throws std::invalid_argument for a non-positive size.
  Image(int width, int height, Rgb background = {255, 255, 255});

  int width() const { return width_; }
  int height() const { return height_; }
  Rgb pixel(int x, int y) const;                            ///< throws std::out_of_range outside the image
  void set(int x, int y, Rgb c);                            ///< throws std::out_of_range outside the image
  const std::vector<uint8_t>& rgb() const { return rgb_; }  ///< rows top to bottom, 3 bytes a pixel

 private:
  std::size_t offset(int x, int y) const;

  int width_, height_;
  std::vector<uint8_t> rgb_;
};

/// The largest image readPng() reads (8192 x 8192, the renderer's largest): a crafted header cannot make it
/// allocate more.
constexpr long long kMaxPngPixels = 8192LL * 8192LL;

/// The image as PNG file bytes (8-bit RGB); throws std::runtime_error if libpng fails.
std::string encodePng(const Image& image);
/// Writes encodePng(image) to path, replacing a regular file there, through kt_common's output-file rules
/// (output_file.hpp: a temporary of a unique name renamed when complete; a device, FIFO, directory or symbolic link
/// at path is refused and left as it is); throws std::runtime_error naming the file on failure.
void writePng(const Image& image, const std::string& path);
/// Reads any PNG as 8-bit RGB; throws std::runtime_error naming the file when it cannot be read, is no PNG or has
/// more than kMaxPngPixels pixels.
Image readPng(const std::string& path);

}  // namespace kt_common
