// Minimal PNG plotting for the training and evaluation tools (kt_train's loss history, kt_evaluate's tip scatter):
// an RGB raster with anti-aliased primitives and an embedded 8x8 bitmap font (printable ASCII plus '±'), a 2-D line
// chart (linear or log axes) and a scatter chart with a viridis colour bar. No ROS, no libtorch; only libpng.
//
// Pixel coordinates: x to the right, y downwards, pixel (i, j) is centred on (i, j).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace kt_inverse::plot {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
  bool operator!=(const Rgb& o) const { return !(*this == o); }
};

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kBlack{0, 0, 0};

class Image {
 public:
  Image(int width, int height, Rgb background = kWhite);

  int width() const { return width_; }
  int height() const { return height_; }
  Rgb pixel(int x, int y) const;                            ///< throws std::out_of_range outside the image
  const std::vector<uint8_t>& rgb() const { return rgb_; }  ///< rows top to bottom, 3 bytes a pixel

  /// Drawing is clipped to [x0, x1] x [y0, y1] (inclusive) intersected with the image.
  void setClip(int x0, int y0, int x1, int y1);
  void resetClip();

  void set(int x, int y, Rgb c);
  void blend(int x, int y, Rgb c, double alpha);         ///< alpha in [0, 1]
  void fillRect(int x0, int y0, int x1, int y1, Rgb c);  ///< inclusive corners
  void rect(int x0, int y0, int x1, int y1, Rgb c);      ///< 1-px outline, inclusive corners
  void line(double x0, double y0, double x1, double y1, Rgb c, double thickness = 1.0);
  void fillCircle(double cx, double cy, double radius, Rgb c);
  void circle(double cx, double cy, double radius, Rgb c, double thickness = 1.0);

  /// UTF-8 text with its top-left corner at (x, y), 8*scale px a character; unknown characters draw as '?'.
  void text(int x, int y, const std::string& s, Rgb c, int scale = 2);
  /// The same text rotated 90 degrees counter-clockwise (reads bottom to top), its bottom-left corner at (x, y).
  void textUp(int x, int y, const std::string& s, Rgb c, int scale = 2);
  static int textWidth(const std::string& s, int scale = 2);
  static int textHeight(int scale = 2) { return 8 * scale; }

 private:
  bool inClip(int x, int y) const { return x >= clip_x0_ && x <= clip_x1_ && y >= clip_y0_ && y <= clip_y1_; }
  /// Coverage-based painting of the pixels near a shape: coverage(px, py) in [0, 1].
  template <class Coverage>
  void paint(double x0, double y0, double x1, double y1, Rgb c, Coverage coverage);

  int width_, height_;
  int clip_x0_, clip_y0_, clip_x1_, clip_y1_;
  std::vector<uint8_t> rgb_;
};

/// The image as PNG file bytes (8-bit RGB); throws std::runtime_error if libpng fails.
std::string encodePng(const Image& image);
/// Writes encodePng(image) to path, replacing a regular file there, through kt_cosserat_sim's safe writer
/// (tools/output_file.hpp: a temporary of a unique name renamed when complete; a device, FIFO, directory or symbolic
/// link at path is refused and left as it is); throws std::runtime_error naming the file on failure. A tool that must
/// also refuse its inputs or an existing file writes encodePng() with that writer itself.
void writePng(const Image& image, const std::string& path);
/// Reads any PNG as 8-bit RGB; throws std::runtime_error naming the file on failure.
Image readPng(const std::string& path);

/// Piecewise-linear approximation of matplotlib's viridis, t clamped to [0, 1] (NaN gives t = 0).
Rgb viridis(double t);

struct Axis {
  std::string title;
  bool log = false;
  std::optional<double> min, max;  ///< automatic from the data when unset
};

struct Series {
  enum Style { kLine, kMarkers, kLineMarkers };
  std::string label;  ///< empty: not in the legend
  std::vector<double> x, y;
  Rgb colour{31, 119, 180};
  Style style = kLine;
  double line_width = 2.0;
  double marker_radius = 3.0;
};

/// Line chart: points with a non-finite coordinate (or <= 0 on a log axis) are skipped and break the line.
struct Chart {
  std::string title;
  Axis x, y;
  std::vector<Series> series;
  int width = 900, height = 600;
};

Image renderChart(const Chart& chart);

struct ColouredPoints {
  enum Marker { kFilledCircle, kRing, kCross };
  std::string label;
  std::vector<double> x, y, c;  ///< c: the colour value of each point (non-finite: grey)
  Marker marker = kFilledCircle;
  int radius = 4;
};

struct ScatterChart {
  std::string title, colour_title;
  Axis x, y;                        ///< log is ignored: scatter axes are linear
  double c_min = 0.0, c_max = 0.0;  ///< colour range; automatic from the data when equal or NaN
  std::vector<ColouredPoints> sets;
  bool equal_aspect = true;  ///< one data unit is as long on both axes
  int width = 900, height = 760;
};

Image renderScatter(const ScatterChart& chart);

/// Fig. 4 of the paper: train and test loss against epoch on a log scale; NaN losses (epoch 0's train loss) skipped.
/// Throws std::invalid_argument when the three series differ in length.
Image renderLossHistory(const std::vector<int>& epoch, const std::vector<double>& train_loss,
                        const std::vector<double>& test_loss, const std::string& title);

/// Fig. 5 of the paper: desired (rings) and achieved (dots) tip positions in metres, limb_base frame (the limb hangs
/// along +x). Drawn in the y-z plane in mm, colour = depth x in mm.
Image renderTipScatter(const std::vector<Eigen::Vector3d>& desired, const std::vector<Eigen::Vector3d>& achieved,
                       const std::string& title);

}  // namespace kt_inverse::plot
