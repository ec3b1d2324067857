// Line and scatter charts of kt_inverse/plot.hpp: axis ranges and ticks, frame, grid, labels, legends, colour bar.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <utility>

#include "kt_inverse/plot.hpp"

namespace kt_inverse::plot {
namespace {

constexpr int kTextScale = 2;
constexpr int kTextH = 8 * kTextScale;
constexpr int kTickLen = 6;
constexpr int kPad = 10;
constexpr Rgb kInk{0, 0, 0};
constexpr Rgb kGrid{218, 218, 218};
constexpr Rgb kMinorGrid{238, 238, 238};
constexpr Rgb kLegendEdge{160, 160, 160};
constexpr Rgb kNoColour{150, 150, 150};

struct Range {
  double lo, hi;
};

struct Tick {
  double value;
  std::string label;  ///< empty: a minor tick
};

/// Data value to pixel along one axis; p_lo is the pixel of range.lo.
struct AxisMap {
  Range range;
  bool log;
  double p_lo, p_hi;
  double operator()(double v) const {
    const double t = log ? (std::log10(v) - std::log10(range.lo)) / (std::log10(range.hi) - std::log10(range.lo))
                         : (v - range.lo) / (range.hi - range.lo);
    return p_lo + t * (p_hi - p_lo);
  }
};

/// The plot area (inclusive pixel corners) and its axes.
struct Frame {
  int x0, y0, x1, y1;
  AxisMap mx, my;
  std::vector<Tick> xt, yt;
};

bool usable(double v, bool log) { return std::isfinite(v) && (!log || v > 0.0); }

std::string format(const char* fmt, double v, int digits = 0) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, digits, v);
  return buf;
}

/// The extent of the usable values; nullopt when there are none.
std::optional<Range> extent(const std::vector<double>& values, bool log) {
  std::optional<Range> r;
  for (const double v : values) {
    if (!usable(v, log)) continue;
    r = r ? Range{std::min(r->lo, v), std::max(r->hi, v)} : Range{v, v};
  }
  return r;
}

/// The data extent padded by 5 % (linear) or widened to whole decades (log); an explicit min/max wins.
Range axisRange(const std::vector<double>& values, const Axis& axis) {
  Range r = extent(values, axis.log).value_or(axis.log ? Range{1.0, 10.0} : Range{0.0, 1.0});
  if (axis.min && usable(*axis.min, axis.log)) r.lo = *axis.min;
  if (axis.max && usable(*axis.max, axis.log)) r.hi = *axis.max;
  if (r.lo > r.hi) std::swap(r.lo, r.hi);
  if (axis.log) {
    if (r.lo == r.hi) r = {r.lo / 10.0, r.hi * 10.0};
    if (!axis.min) r.lo = std::pow(10.0, std::floor(std::log10(r.lo) + 1e-9));
    if (!axis.max) r.hi = std::pow(10.0, std::ceil(std::log10(r.hi) - 1e-9));
    return r;
  }
  if (r.lo == r.hi) {
    const double half = r.lo == 0.0 ? 1.0 : std::abs(r.lo) * 0.1;
    r = {r.lo - half, r.hi + half};
  }
  const double pad = 0.05 * (r.hi - r.lo);
  return {axis.min ? r.lo : r.lo - pad, axis.max ? r.hi : r.hi + pad};
}

std::vector<Tick> linearTicks(Range r, int target) {
  const double raw = (r.hi - r.lo) / std::max(1, target);
  if (!std::isfinite(raw) || raw <= 0.0) return {};  // a range beyond double's reach gets no ticks
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0) * mag;
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  const bool exponent = std::max(std::abs(r.lo), std::abs(r.hi)) >= 1e6 || decimals > 5;
  std::vector<Tick> ticks;
  for (double k = std::ceil(r.lo / step - 1e-9); k * step <= r.hi + 1e-9 * step; k += 1.0) {
    const double v = std::abs(k) < 0.5 ? 0.0 : k * step;  // avoids "-0"
    ticks.push_back({v, exponent ? format("%.*g", v, 3) : format("%.*f", v, decimals)});
  }
  return ticks;
}

/// Decades (labelled every `stride` decades as "1e-3") with minor ticks at 2..9.
std::vector<Tick> logTicks(Range r, int stride) {
  std::vector<Tick> ticks;
  const int first = static_cast<int>(std::floor(std::log10(r.lo))),
            last = static_cast<int>(std::ceil(std::log10(r.hi)));
  const auto inside = [&](double v) { return v >= r.lo * (1 - 1e-9) && v <= r.hi * (1 + 1e-9); };
  int majors = 0;
  for (int e = first; e <= last; ++e) majors += inside(std::pow(10.0, e)) ? 1 : 0;
  for (int e = first; e <= last; ++e) {
    for (int m = 1; m <= 9; ++m) {
      const double v = m * std::pow(10.0, e);
      if (!inside(v)) continue;
      // A range within a decade or two would show too few labels: label 2 and 5 as well.
      const bool labelled = m == 1 ? (e - first) % stride == 0 : majors <= 2 && (m == 2 || m == 5);
      ticks.push_back({v, labelled ? std::to_string(m) + "e" + std::to_string(e) : ""});
    }
  }
  return ticks;
}

/// The densest ticks whose labels keep 30 px apart; `extent` is a label's size along the axis.
std::vector<Tick> fittingTicks(Range r, bool log, const AxisMap& map, const std::function<int(const Tick&)>& extent) {
  const int pixels = static_cast<int>(std::abs(map.p_hi - map.p_lo));
  for (int density = 0;; ++density) {
    std::vector<Tick> ticks = log ? logTicks(r, 1 + density) : linearTicks(r, std::max(2, pixels / 90 - density));
    double last = std::numeric_limits<double>::quiet_NaN();
    int last_extent = 0;
    bool fits = true;
    for (const Tick& t : ticks) {
      if (t.label.empty()) continue;
      const double p = map(t.value);
      fits = fits && (std::isnan(last) || std::abs(p - last) >= (last_extent + extent(t)) / 2.0 + 30);
      last = p;
      last_extent = extent(t);
    }
    if (fits || density > 40) return ticks;
  }
}

int maxLabelWidth(const std::vector<Tick>& ticks) {
  int w = 0;
  for (const Tick& t : ticks) w = std::max(w, Image::textWidth(t.label, kTextScale));
  return w;
}

void drawTitle(Image& img, const std::string& title) {
  if (title.empty()) return;
  const int scale = Image::textWidth(title, kTextScale) + 2 * kPad <= img.width() ? kTextScale : 1;
  const int x = (img.width() - Image::textWidth(title, scale)) / 2;
  // Twice, one pixel apart: a bold face for the title.
  img.text(x, kPad + 4, title, kInk, scale);
  img.text(x + 1, kPad + 4, title, kInk, scale);
}

void drawGrid(Image& img, const Frame& f) {
  for (const bool major : {false, true}) {
    const Rgb c = major ? kGrid : kMinorGrid;
    for (const Tick& t : f.xt) {
      if (t.label.empty() != major) img.fillRect(std::lround(f.mx(t.value)), f.y0, std::lround(f.mx(t.value)), f.y1, c);
    }
    for (const Tick& t : f.yt) {
      if (t.label.empty() != major) img.fillRect(f.x0, std::lround(f.my(t.value)), f.x1, std::lround(f.my(t.value)), c);
    }
  }
}

void drawAxes(Image& img, const Frame& f, const Axis& ax, const Axis& ay) {
  img.rect(f.x0, f.y0, f.x1, f.y1, kInk);
  for (const Tick& t : f.xt) {
    const int x = std::lround(f.mx(t.value)), len = t.label.empty() ? kTickLen / 2 : kTickLen;
    img.fillRect(x, f.y1 + 1, x, f.y1 + len, kInk);
    img.text(x - Image::textWidth(t.label, kTextScale) / 2, f.y1 + kTickLen + 6, t.label, kInk, kTextScale);
  }
  for (const Tick& t : f.yt) {
    const int y = std::lround(f.my(t.value)), len = t.label.empty() ? kTickLen / 2 : kTickLen;
    img.fillRect(f.x0 - len, y, f.x0 - 1, y, kInk);
    const int w = Image::textWidth(t.label, kTextScale);
    img.text(f.x0 - kTickLen - 6 - w, y - kTextH / 2, t.label, kInk, kTextScale);
  }
  const int title_y = f.y1 + kTickLen + 6 + kTextH + 12;
  img.text((f.x0 + f.x1 - Image::textWidth(ax.title, kTextScale)) / 2, title_y, ax.title, kInk, kTextScale);
  const int title_x = f.x0 - kTickLen - 6 - maxLabelWidth(f.yt) - 12 - kTextH;
  img.textUp(title_x, (f.y0 + f.y1 + Image::textWidth(ay.title, kTextScale)) / 2, ay.title, kInk, kTextScale);
}

int topMargin(const std::string& title) { return title.empty() ? 2 * kPad : 2 * kPad + kTextH + 16; }
constexpr int kBottomMargin = kTickLen + 6 + kTextH + 12 + kTextH + 14;
int leftMargin(const std::vector<Tick>& yt) { return 14 + kTextH + 12 + maxLabelWidth(yt) + 6 + kTickLen; }

/// Frame of a chart with the given outer margins: the y ticks set the left margin, hence the x extent.
Frame makeFrame(const Image& img, Range rx, Range ry, bool xlog, bool ylog, int top, int right) {
  Frame f{};
  f.y0 = top;
  f.y1 = img.height() - 1 - kBottomMargin;
  f.my = {ry, ylog, double(f.y1), double(f.y0)};
  f.yt = fittingTicks(ry, ylog, f.my, [](const Tick&) { return kTextH; });
  f.x0 = leftMargin(f.yt);
  f.x1 = img.width() - 1 - right;
  f.mx = {rx, xlog, double(f.x0), double(f.x1)};
  f.xt = fittingTicks(rx, xlog, f.mx, [](const Tick& t) { return Image::textWidth(t.label, kTextScale); });
  return f;
}

void drawMarker(Image& img, double x, double y, ColouredPoints::Marker m, double r, Rgb c) {
  switch (m) {
    case ColouredPoints::kFilledCircle: {
      img.fillCircle(x, y, r, c);
      // A darker rim keeps light colours visible on white and overlapping dots apart.
      img.circle(x, y, r, {uint8_t(c.r * 0.55), uint8_t(c.g * 0.55), uint8_t(c.b * 0.55)}, 1.0);
      break;
    }
    case ColouredPoints::kRing: img.circle(x, y, r, c, 2.0); break;
    case ColouredPoints::kCross: {
      img.line(x - r, y - r, x + r, y + r, c, 2.0);
      img.line(x - r, y + r, x + r, y - r, c, 2.0);
      break;
    }
  }
}

void drawSeries(Image& img, const Frame& f, const Series& s) {
  const size_t n = std::min(s.x.size(), s.y.size());
  const auto ok = [&](size_t i) { return usable(s.x[i], f.mx.log) && usable(s.y[i], f.my.log); };
  if (s.style != Series::kMarkers) {
    for (size_t i = 1; i < n; ++i) {
      if (ok(i - 1) && ok(i))
        img.line(f.mx(s.x[i - 1]), f.my(s.y[i - 1]), f.mx(s.x[i]), f.my(s.y[i]), s.colour, s.line_width);
    }
  }
  if (s.style != Series::kLine) {
    for (size_t i = 0; i < n; ++i) {
      if (ok(i)) img.fillCircle(f.mx(s.x[i]), f.my(s.y[i]), s.marker_radius, s.colour);
    }
  }
}

void drawLineLegend(Image& img, const Frame& f, const std::vector<Series>& series) {
  constexpr int kSample = 34, kRow = kTextH + 8;
  int label_w = 0, rows = 0;
  for (const Series& s : series) {
    if (s.label.empty()) continue;
    label_w = std::max(label_w, Image::textWidth(s.label, kTextScale));
    ++rows;
  }
  if (rows == 0) return;
  const int w = kPad + kSample + 8 + label_w + kPad, h = rows * kRow + 8;
  const int x0 = f.x1 - 12 - w, y0 = f.y0 + 12;
  img.fillRect(x0, y0, x0 + w, y0 + h, kWhite);
  img.rect(x0, y0, x0 + w, y0 + h, kLegendEdge);
  int y = y0 + 4 + kRow / 2;
  for (const Series& s : series) {
    if (s.label.empty()) continue;
    if (s.style != Series::kMarkers) img.line(x0 + kPad, y, x0 + kPad + kSample, y, s.colour, s.line_width);
    if (s.style != Series::kLine) img.fillCircle(x0 + kPad + kSample / 2.0, y, s.marker_radius, s.colour);
    img.text(x0 + kPad + kSample + 8, y - kTextH / 2, s.label, kInk, kTextScale);
    y += kRow;
  }
}

}  // namespace

Image renderChart(const Chart& chart) {
  Image img(chart.width, chart.height);
  std::vector<double> xs, ys;
  for (const Series& s : chart.series) {
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!usable(s.x[i], chart.x.log) || !usable(s.y[i], chart.y.log)) continue;
      xs.push_back(s.x[i]);
      ys.push_back(s.y[i]);
    }
  }
  const Frame f = makeFrame(img, axisRange(xs, chart.x), axisRange(ys, chart.y), chart.x.log, chart.y.log,
                            topMargin(chart.title), 4 * kPad);
  drawGrid(img, f);
  img.setClip(f.x0 + 1, f.y0 + 1, f.x1 - 1, f.y1 - 1);
  for (const Series& s : chart.series) drawSeries(img, f, s);
  img.resetClip();
  drawAxes(img, f, chart.x, chart.y);
  drawLineLegend(img, f, chart.series);
  drawTitle(img, chart.title);
  return img;
}

namespace {

constexpr int kBarGap = 24, kBarWidth = 22;

/// Widens the range with fewer data units per pixel so that both axes have the same scale.
void equalise(Range& rx, Range& ry, const Frame& f) {
  const double sx = (rx.hi - rx.lo) / (f.x1 - f.x0), sy = (ry.hi - ry.lo) / (f.y1 - f.y0);
  Range& r = sx < sy ? rx : ry;
  const double half = 0.5 * std::max(sx, sy) * (sx < sy ? f.x1 - f.x0 : f.y1 - f.y0);
  const double mid = 0.5 * (r.lo + r.hi);
  r = {mid - half, mid + half};
}

Range colourRange(const ScatterChart& chart) {
  if (std::isfinite(chart.c_min) && std::isfinite(chart.c_max) && chart.c_min < chart.c_max) {
    return {chart.c_min, chart.c_max};
  }
  std::vector<double> cs;
  for (const ColouredPoints& set : chart.sets) cs.insert(cs.end(), set.c.begin(), set.c.end());
  const Range r = extent(cs, false).value_or(Range{0.0, 1.0});
  return r.lo < r.hi ? r : Range{r.lo - 0.5, r.hi + 0.5};
}

int colourBarRight(const std::vector<Tick>& ct) {
  return kBarGap + kBarWidth + kTickLen + 6 + maxLabelWidth(ct) + 12 + kTextH + 14;
}

void drawColourBar(Image& img, const Frame& f, Range cr, const std::vector<Tick>& ct, const std::string& title) {
  const int bx0 = f.x1 + kBarGap, bx1 = bx0 + kBarWidth - 1;
  for (int y = f.y0; y <= f.y1; ++y) img.fillRect(bx0, y, bx1, y, viridis(double(f.y1 - y) / (f.y1 - f.y0)));
  img.rect(bx0 - 1, f.y0 - 1, bx1 + 1, f.y1 + 1, kInk);
  const AxisMap map{cr, false, double(f.y1), double(f.y0)};
  for (const Tick& t : ct) {
    const int y = std::lround(map(t.value));
    img.fillRect(bx1 + 1, y, bx1 + kTickLen, y, kInk);
    img.text(bx1 + kTickLen + 6, y - kTextH / 2, t.label, kInk, kTextScale);
  }
  const int title_x = bx1 + kTickLen + 6 + maxLabelWidth(ct) + 12;
  img.textUp(title_x, (f.y0 + f.y1 + Image::textWidth(title, kTextScale)) / 2, title, kInk, kTextScale);
}

/// One row above the plot area, right-aligned: each set's marker (in grey: colour is the scale's) and label.
void drawScatterLegend(Image& img, const Frame& f, const std::vector<ColouredPoints>& sets) {
  constexpr Rgb kMarkerInk{80, 80, 80};
  int x = f.x1;
  const int y = f.y0 - 8 - kTextH / 2;
  for (auto it = sets.rbegin(); it != sets.rend(); ++it) {
    if (it->label.empty()) continue;
    x -= Image::textWidth(it->label, kTextScale);
    img.text(x, y - kTextH / 2, it->label, kInk, kTextScale);
    x -= 12 + it->radius;
    drawMarker(img, x, y, it->marker, it->radius, kMarkerInk);
    x -= it->radius + 24;
  }
}

}  // namespace

Image renderScatter(const ScatterChart& chart) {
  Image img(chart.width, chart.height);
  std::vector<double> xs, ys;
  for (const ColouredPoints& set : chart.sets) {
    for (size_t i = 0; i < std::min(set.x.size(), set.y.size()); ++i) {
      if (!usable(set.x[i], false) || !usable(set.y[i], false)) continue;
      xs.push_back(set.x[i]);
      ys.push_back(set.y[i]);
    }
  }
  Axis ax = chart.x, ay = chart.y;
  ax.log = ay.log = false;
  const Range cr = colourRange(chart);
  const int top = topMargin(chart.title) + kTextH + 8;
  const AxisMap bar{cr, false, double(img.height() - 1 - kBottomMargin), double(top)};  // spans the frame's height
  const std::vector<Tick> ct = fittingTicks(cr, false, bar, [](const Tick&) { return kTextH; });
  const Range rx0 = axisRange(xs, ax), ry0 = axisRange(ys, ay);
  Frame f = makeFrame(img, rx0, ry0, false, false, top, colourBarRight(ct));
  // Twice: equalising changes the y labels, whose width moves the frame's left edge.
  for (int pass = 0; chart.equal_aspect && pass < 2; ++pass) {
    Range rx = rx0, ry = ry0;
    equalise(rx, ry, f);
    f = makeFrame(img, rx, ry, false, false, top, colourBarRight(ct));
  }
  drawGrid(img, f);
  img.setClip(f.x0 + 1, f.y0 + 1, f.x1 - 1, f.y1 - 1);
  for (const ColouredPoints& set : chart.sets) {
    const size_t n = std::min(set.x.size(), set.y.size());
    for (size_t i = 0; i < n; ++i) {
      if (!usable(set.x[i], false) || !usable(set.y[i], false)) continue;
      const double c = i < set.c.size() ? set.c[i] : std::numeric_limits<double>::quiet_NaN();
      const Rgb colour = std::isfinite(c) ? viridis((c - cr.lo) / (cr.hi - cr.lo)) : kNoColour;
      drawMarker(img, f.mx(set.x[i]), f.my(set.y[i]), set.marker, set.radius, colour);
    }
  }
  img.resetClip();
  drawAxes(img, f, ax, ay);
  drawColourBar(img, f, cr, ct, chart.colour_title);
  drawScatterLegend(img, f, chart.sets);
  drawTitle(img, chart.title);
  return img;
}

}  // namespace kt_inverse::plot
