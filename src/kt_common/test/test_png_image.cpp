// kt_common/png_image.hpp: the PNG round trip keeps size and pixels, writePng writes encodePng's bytes through the
// output-file rules (never through a link; an unwritable path named), readPng refuses what is no regular file, no
// PNG or a crafted size before allocating for it.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <zlib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "kt_common/png_image.hpp"

using kt_common::Image;
using kt_common::Rgb;
namespace fs = std::filesystem;

namespace {

fs::path tempDir() {
  std::string pattern = (fs::temp_directory_path() / "kt_png_image_test_XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
  return pattern;
}

std::string readError(const std::string& path) {
  try {
    kt_common::readPng(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

void putBigEndian(std::string& bytes, std::size_t at, uint32_t value) {
  for (int k = 0; k < 4; ++k) bytes[at + k] = static_cast<char>(value >> (24 - 8 * k) & 0xff);
}

}  // namespace

TEST(PngImage, PixelsAndBounds) {
  Image img(3, 2, {9, 8, 7});
  EXPECT_EQ(img.pixel(2, 1), (Rgb{9, 8, 7}));
  img.set(2, 1, {1, 2, 3});
  EXPECT_EQ(img.pixel(2, 1), (Rgb{1, 2, 3}));
  EXPECT_EQ(img.rgb().size(), 18u);
  EXPECT_EQ(img.rgb()[15], 1);
  EXPECT_THROW(img.pixel(3, 0), std::out_of_range);
  EXPECT_THROW(img.set(0, -1, {}), std::out_of_range);
  EXPECT_THROW(Image(0, 4), std::invalid_argument);
}

TEST(PngImage, RoundTripKeepsSizeAndPixels) {
  Image img(7, 5, {10, 20, 30});
  img.set(0, 0, {255, 0, 0});
  img.set(6, 4, {0, 255, 0});
  img.set(3, 2, {1, 2, 3});
  const fs::path dir = tempDir();
  const std::string path = (dir / "round_trip.png").string();
  kt_common::writePng(img, path);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // no temporary left
  const Image back = kt_common::readPng(path);
  ASSERT_EQ(back.width(), 7);
  ASSERT_EQ(back.height(), 5);
  EXPECT_EQ(back.rgb(), img.rgb());
  EXPECT_EQ(back.pixel(3, 2), (Rgb{1, 2, 3}));
  fs::remove_all(dir);
}

TEST(PngImage, EncodesTheBytesWritePngWrites) {
  const Image img(3, 2, {9, 8, 7});
  const std::string bytes = kt_common::encodePng(img);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const fs::path dir = tempDir();
  const std::string path = (dir / "a.png").string();
  kt_common::writePng(img, path);
  std::ifstream in(path, std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), bytes);
  fs::remove_all(dir);
}

// The image is replaced, never written through a link: neither one at the path nor one at PATH.tmp (the fixed
// temporary name of earlier versions). The file a link names keeps its content; a later write still works.
TEST(PngImage, NeverWritesThroughASymbolicLink) {
  const fs::path dir = tempDir();
  const std::string victim = (dir / "victim.txt").string(), path = (dir / "figure.png").string();
  std::ofstream(victim) << "precious";
  fs::create_symlink(victim, path + ".tmp");
  kt_common::writePng(Image(4, 4), path);
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(path)));
  EXPECT_EQ(kt_common::readPng(path).width(), 4);
  const std::string link = (dir / "link.png").string();
  fs::create_symlink(victim, link);
  try {
    kt_common::writePng(Image(4, 4), link);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(link + " is a symbolic link"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_symlink(link));
  std::ifstream in(victim);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "precious");
  kt_common::writePng(Image(5, 5), path);
  EXPECT_EQ(kt_common::readPng(path).width(), 5);
  fs::remove_all(dir);
}

TEST(PngImage, UnwritablePathThrowsNamingIt) {
  const std::string path = "/nonexistent_kt_png_dir/figure.png";
  try {
    kt_common::writePng(Image(4, 4), path);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_NE(readError(path).find(path), std::string::npos);
}

TEST(PngImage, ReadRefusesAFifoADirectoryAndNoPng) {
  const fs::path dir = tempDir();
  const std::string fifo = (dir / "fifo.png").string(), text = (dir / "text.png").string();
  ASSERT_EQ(0, mkfifo(fifo.c_str(), 0600));
  EXPECT_NE(readError(fifo).find("not a regular file"), std::string::npos) << readError(fifo);
  EXPECT_NE(readError(dir.string()).find("not a regular file"), std::string::npos);
  std::ofstream(text) << "not a picture";
  EXPECT_NE(readError(text).find("cannot read PNG " + text), std::string::npos);
  fs::remove_all(dir);
}

// A valid header of 100000 x 100000 pixels (30 GB as RGB): refused from the header, nothing allocated for it.
TEST(PngImage, ReadRefusesACraftedSize) {
  std::string bytes = kt_common::encodePng(Image(1, 1));
  const std::size_t ihdr = 8 + 4;  // signature, chunk length; then "IHDR", width, height, ...
  ASSERT_EQ(bytes.substr(ihdr, 4), "IHDR");
  putBigEndian(bytes, ihdr + 4, 100000);
  putBigEndian(bytes, ihdr + 8, 100000);
  const auto* chunk = reinterpret_cast<const Bytef*>(bytes.data() + ihdr);
  putBigEndian(bytes, ihdr + 4 + 13, static_cast<uint32_t>(crc32(crc32(0L, Z_NULL, 0), chunk, 4 + 13)));
  const fs::path dir = tempDir();
  const std::string path = (dir / "huge.png").string();
  std::ofstream(path, std::ios::binary) << bytes;
  EXPECT_NE(readError(path).find("100000 x 100000 pixels, more than"), std::string::npos) << readError(path);
  fs::remove_all(dir);
}
