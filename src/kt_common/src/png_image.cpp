#include "kt_common/png_image.hpp"

#include <fcntl.h>
#include <png.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "kt_common/output_file.hpp"

namespace kt_common {

Image::Image(int width, int height, Rgb background) : width_(width), height_(height) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("Image: non-positive size");
  rgb_.resize(static_cast<std::size_t>(width) * height * 3);
  for (std::size_t i = 0; i < rgb_.size(); i += 3) {
    rgb_[i] = background.r;
    rgb_[i + 1] = background.g;
    rgb_[i + 2] = background.b;
  }
}

std::size_t Image::offset(int x, int y) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) throw std::out_of_range("Image: pixel outside the image");
  return (static_cast<std::size_t>(y) * width_ + x) * 3;
}

Rgb Image::pixel(int x, int y) const {
  const std::size_t i = offset(x, y);
  return {rgb_[i], rgb_[i + 1], rgb_[i + 2]};
}

void Image::set(int x, int y, Rgb c) {
  const std::size_t i = offset(x, y);
  rgb_[i] = c.r;
  rgb_[i + 1] = c.g;
  rgb_[i + 2] = c.b;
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
  writeOutputBytes({path, /*force=*/true, {}, /*create_folders=*/false}, encodePng(image));
}

namespace {

// path opened for reading, refused unless it is a regular file (a FIFO would block, a device never end).
std::unique_ptr<FILE, int (*)(FILE*)> openRegular(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot read PNG " + path + ": " + std::strerror(errno));
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
    ::close(fd);
    throw std::runtime_error("cannot read PNG " + path + ": not a regular file");
  }
  FILE* file = ::fdopen(fd, "rb");
  if (!file) {
    ::close(fd);
    throw std::runtime_error("cannot read PNG " + path + ": " + std::strerror(errno));
  }
  return {file, &std::fclose};
}

}  // namespace

Image readPng(const std::string& path) {
  const auto file = openRegular(path);
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_stdio(&png, file.get())) {
    throw std::runtime_error("cannot read PNG " + path + ": " + png.message);
  }
  if (static_cast<long long>(png.width) * png.height > kMaxPngPixels) {
    const std::string size = std::to_string(png.width) + " x " + std::to_string(png.height);
    png_image_free(&png);
    throw std::runtime_error("cannot read PNG " + path + ": " + size + " pixels, more than " +
                             std::to_string(kMaxPngPixels));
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
      const std::size_t i = (static_cast<std::size_t>(y) * image.width() + x) * 3;
      image.set(x, y, {buffer[i], buffer[i + 1], buffer[i + 2]});
    }
  }
  return image;
}

}  // namespace kt_common
