// kt_inverse_plot: PNG input/output, the font, viridis and where the charts put things (found from the pixels).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

#include "kt_inverse/plot.hpp"

namespace plot = kt_inverse::plot;
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr plot::Rgb kRed{220, 20, 30};

fs::path tempDir() {
  std::string pattern = (fs::temp_directory_path() / "kt_plot_test_XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
  return pattern;
}

bool black(const plot::Image& img, int x, int y) { return img.pixel(x, y) == plot::kBlack; }

int countColour(const plot::Image& img, plot::Rgb c, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) n += img.pixel(x, y) == c ? 1 : 0;
  }
  return n;
}

struct Box {
  int x0 = -1, y0 = -1, x1 = -1, y1 = -1;
};

/// The plot frame: the first two long vertical black lines (left to right) and the long horizontal ones between.
Box findFrame(const plot::Image& img) {
  Box b;
  const auto vertical = [&](int x) {
    int n = 0;
    for (int y = 0; y < img.height(); ++y) n += black(img, x, y) ? 1 : 0;
    return n > img.height() / 2;
  };
  for (int x = 0; x < img.width() && b.x1 < 0; ++x) {
    if (!vertical(x)) continue;
    (b.x0 < 0 ? b.x0 : b.x1) = x;
  }
  if (b.x1 < 0) return b;
  for (int y = 0; y < img.height(); ++y) {
    int n = 0;
    for (int x = b.x0; x <= b.x1; ++x) n += black(img, x, y) ? 1 : 0;
    if (n < (b.x1 - b.x0) * 9 / 10) continue;
    if (b.y0 < 0) b.y0 = y;
    b.y1 = y;
  }
  return b;
}

void expectFrame(const plot::Image& img) {
  const Box b = findFrame(img);
  EXPECT_GE(b.x0, 0);
  EXPECT_GT(b.x1, b.x0 + 100);
  EXPECT_GT(b.y1, b.y0 + 100);
}

plot::Chart horizontalLineChart() {
  plot::Chart chart;
  chart.title = "horizontal line";
  chart.x = {"x", false, 0.0, 10.0};
  chart.y = {"y", false, 0.0, 10.0};
  plot::Series s;  // no label: no legend sample of the colour
  s.x = {-5.0, 15.0};
  s.y = {5.0, 5.0};
  s.colour = kRed;
  chart.series.push_back(s);
  return chart;
}

}  // namespace

TEST(PlotPng, RoundTripKeepsSizeAndPixels) {
  plot::Image img(7, 5, {10, 20, 30});
  img.set(0, 0, {255, 0, 0});
  img.set(6, 4, {0, 255, 0});
  img.set(3, 2, {1, 2, 3});
  const fs::path dir = tempDir();
  const std::string path = (dir / "round_trip.png").string();
  plot::writePng(img, path);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // no temporary left
  const plot::Image back = plot::readPng(path);
  ASSERT_EQ(back.width(), 7);
  ASSERT_EQ(back.height(), 5);
  EXPECT_EQ(back.rgb(), img.rgb());
  EXPECT_EQ(back.pixel(3, 2), (plot::Rgb{1, 2, 3}));
  fs::remove_all(dir);
}

TEST(PlotPng, EncodesTheBytesWritePngWrites) {
  const plot::Image img(3, 2, {9, 8, 7});
  const std::string bytes = plot::encodePng(img);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const fs::path dir = tempDir();
  const std::string path = (dir / "a.png").string();
  plot::writePng(img, path);
  std::ifstream in(path, std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), bytes);
  fs::remove_all(dir);
}

// The figure is replaced, never written through a link: neither one at the figure nor one at PATH.tmp (the fixed
// temporary name of earlier versions). The file a link names keeps its content; a later write still works.
TEST(PlotPng, NeverWritesThroughASymbolicLink) {
  const fs::path dir = tempDir();
  const std::string victim = (dir / "victim.txt").string(), path = (dir / "figure.png").string();
  std::ofstream(victim) << "precious";
  fs::create_symlink(victim, path + ".tmp");
  plot::writePng(plot::Image(4, 4), path);
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(path)));
  EXPECT_EQ(plot::readPng(path).width(), 4);
  const std::string link = (dir / "link.png").string();
  fs::create_symlink(victim, link);
  try {
    plot::writePng(plot::Image(4, 4), link);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(link + " is a symbolic link"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_symlink(link));
  std::ifstream in(victim);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "precious");
  plot::writePng(plot::Image(5, 5), path);
  EXPECT_EQ(plot::readPng(path).width(), 5);
  fs::remove_all(dir);
}

TEST(PlotPng, UnwritablePathThrowsNamingIt) {
  const std::string path = "/nonexistent_kt_plot_dir/figure.png";
  try {
    plot::writePng(plot::Image(4, 4), path);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_THROW(plot::readPng(path), std::runtime_error);
}

TEST(PlotFont, GlyphsHaveInkAndSpaceHasNone) {
  plot::Image img(40, 20);
  img.text(0, 0, "A", plot::kBlack, 2);
  EXPECT_GT(countColour(img, plot::kBlack, 0, 0, 15, 15), 20);
  plot::Image blank(40, 20);
  blank.text(0, 0, " ", plot::kBlack, 2);
  EXPECT_EQ(countColour(blank, plot::kBlack, 0, 0, 39, 19), 0);
  EXPECT_EQ(plot::Image::textWidth("1e-3", 2), 64);
  EXPECT_EQ(plot::Image::textWidth("\u00b1", 2), 16);  // one cell for a two-byte character
}

TEST(PlotFont, PlusMinusHasItsOwnGlyph) {
  plot::Image pm(16, 16), question(16, 16);
  pm.text(0, 0, "\u00b1", plot::kBlack, 2);
  question.text(0, 0, "?", plot::kBlack, 2);
  EXPECT_GT(countColour(pm, plot::kBlack, 0, 0, 15, 15), 0);
  EXPECT_NE(pm.rgb(), question.rgb());
}

TEST(PlotColour, ViridisEndpoints) {
  EXPECT_EQ(plot::viridis(0.0), (plot::Rgb{68, 1, 84}));
  EXPECT_EQ(plot::viridis(1.0), (plot::Rgb{253, 231, 37}));
  EXPECT_EQ(plot::viridis(-3.0), plot::viridis(0.0));
  EXPECT_EQ(plot::viridis(7.0), plot::viridis(1.0));
  EXPECT_EQ(plot::viridis(kNaN), plot::viridis(0.0));
}

TEST(PlotChart, SeriesLandsWhereItsDataMapsAndIsClippedToTheFrame) {
  const plot::Image img = plot::renderChart(horizontalLineChart());
  const Box b = findFrame(img);
  ASSERT_GE(b.x0, 0);
  ASSERT_GT(b.y1, b.y0);
  // y = 5 of [0, 10] is halfway up the frame; the line spans the whole frame width.
  const int y = static_cast<int>(std::lround(0.5 * (b.y0 + b.y1)));
  EXPECT_EQ(img.pixel((b.x0 + b.x1) / 2, y), kRed);
  EXPECT_EQ(img.pixel(b.x0 + 3, y), kRed);
  EXPECT_EQ(img.pixel(b.x1 - 3, y), kRed);
  EXPECT_EQ(countColour(img, kRed, 0, 0, b.x0, img.height() - 1), 0);
  EXPECT_EQ(countColour(img, kRed, b.x1, 0, img.width() - 1, img.height() - 1), 0);
  EXPECT_EQ(countColour(img, kRed, 0, 0, img.width() - 1, y - 3), 0);
  EXPECT_EQ(countColour(img, kRed, 0, y + 3, img.width() - 1, img.height() - 1), 0);
}

TEST(PlotChart, LogAxisSkipsNonPositiveValues) {
  plot::Chart chart;
  chart.y.log = true;
  plot::Series s;
  s.x = {0, 1, 2, 3, 4, 5, 6};
  s.y = {1.0, 0.0, -1.0, 10.0, kNaN, 100.0, std::numeric_limits<double>::infinity()};
  s.colour = kRed;
  s.style = plot::Series::kLineMarkers;
  chart.series.push_back(s);
  plot::Image img(1, 1);
  ASSERT_NO_THROW(img = plot::renderChart(chart));
  expectFrame(img);
  EXPECT_GT(countColour(img, kRed, 0, 0, img.width() - 1, img.height() - 1), 0);

  chart.series[0].y = {0.0, -2.0, 0.0, -1.0, 0.0, -5.0, 0.0};
  ASSERT_NO_THROW(img = plot::renderChart(chart));
  expectFrame(img);
  EXPECT_EQ(countColour(img, kRed, 0, 0, img.width() - 1, img.height() - 1), 0);
}

TEST(PlotChart, EmptyAndNaNDataDrawAFrame) {
  plot::Chart empty;
  empty.title = "nothing";
  expectFrame(plot::renderChart(empty));

  plot::Chart nan;
  nan.series.push_back({"nan", {kNaN, kNaN}, {kNaN, 1.0}, kRed});
  nan.series.push_back({"empty", {}, {}, kRed});
  nan.series.push_back({"ragged", {1.0, 2.0, 3.0}, {1.0}, kRed});
  expectFrame(plot::renderChart(nan));

  plot::ScatterChart scatter;
  scatter.sets.push_back({"nan", {kNaN}, {kNaN}, {kNaN}});
  expectFrame(plot::renderScatter(scatter));
}

TEST(PlotChart, DifferentChartsGiveDifferentImages) {
  plot::Chart a = horizontalLineChart();
  plot::Chart b = a;
  b.series[0].y = {2.0, 2.0};
  EXPECT_NE(plot::renderChart(a).rgb(), plot::renderChart(b).rgb());
  EXPECT_EQ(plot::renderChart(a).rgb(), plot::renderChart(a).rgb());
}

TEST(PlotScatter, PointAtTheTopOfTheColourRangeHasTheColourBarsTopColour) {
  plot::ScatterChart chart;
  chart.title = "colour";
  chart.colour_title = "c";
  chart.x = {"x", false, 0.0, 10.0};
  chart.y = {"y", false, 0.0, 10.0};
  chart.equal_aspect = false;
  chart.c_min = 0.0;
  chart.c_max = 2.0;
  chart.sets.push_back({"points", {2.5, 7.5}, {5.0, 5.0}, {2.0, 0.0}, plot::ColouredPoints::kFilledCircle, 6});
  const plot::Image img = plot::renderScatter(chart);
  const Box b = findFrame(img);
  ASSERT_GT(b.x1, b.x0);
  const int y = static_cast<int>(std::lround(0.5 * (b.y0 + b.y1)));
  const plot::Rgb hot = img.pixel(static_cast<int>(std::lround(b.x0 + 0.25 * (b.x1 - b.x0))), y);
  const plot::Rgb cold = img.pixel(static_cast<int>(std::lround(b.x0 + 0.75 * (b.x1 - b.x0))), y);
  EXPECT_EQ(hot, plot::viridis(1.0));
  EXPECT_EQ(cold, plot::viridis(0.0));
  // The colour bar, right of the frame, spans the frame's height: c_max at the top, c_min at the bottom.
  EXPECT_GT(countColour(img, hot, b.x1 + 1, b.y0, img.width() - 1, b.y0), 10);
  EXPECT_GT(countColour(img, cold, b.x1 + 1, b.y1, img.width() - 1, b.y1), 10);
}

TEST(PlotFigures, LossHistoryAndTipScatterRenderAndWrite) {
  const fs::path dir = tempDir();
  const std::string loss = (dir / "loss.png").string(), tips = (dir / "tips.png").string();
  plot::writePng(plot::renderLossHistory({0, 1, 2, 3}, {kNaN, 0.5, 0.1, 0.05}, {0.9, 0.4, 0.2, 0.1}, "loss"), loss);
  plot::writePng(
      plot::renderTipScatter({{0.5, 0.1, -0.1}, {0.55, -0.2, 0.0}}, {{0.51, 0.09, -0.1}, {0.54, -0.2, 0.01}}, "tips"),
      tips);
  EXPECT_EQ(plot::readPng(loss).width(), 900);
  EXPECT_EQ(plot::readPng(tips).height(), 760);
  EXPECT_THROW(plot::renderLossHistory({0, 1}, {1.0}, {1.0, 2.0}, "ragged"), std::invalid_argument);
  fs::remove_all(dir);
}
