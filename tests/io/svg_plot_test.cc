// SVG line plots: the ticks, the reduction of long lines, and where a line's samples land in the document
// (read back from the SVG text and mapped to data with the axes' frame, computed here independently).
#include "mrvs/io/svg_plot.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "mrvs/common/process.h"
#include "mrvs/test/svg_util.h"

namespace mrvs::io {
namespace {

// Ticks of the step s inside [lo, hi], counted without NiceTicks.
int TicksOfStep(double lo, double hi, double s) {
  return static_cast<int>(std::floor(hi / s + 1e-9) - std::ceil(lo / s - 1e-9)) + 1;
}

// The 1-2-5 step after s: 1 -> 2 -> 5 -> 10.
double NextStep(double s) {
  const double p = std::pow(10.0, std::floor(std::log10(s) + 1e-9));
  const double m = std::round(s / p);
  return m == 1 ? 2 * p : m == 2 ? 5 * p : 10 * p;
}

TEST(SvgPlot, TicksAreTheLargestOneTwoFiveStepWithEnoughTicks) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const double scale = std::pow(10.0, std::floor(8 * unit(rng)));
    double lo = scale * unit(rng) * 10, hi = scale * unit(rng) * 10;
    if (hi < lo) std::swap(lo, hi);
    if (hi - lo < 1e-6 * scale) continue;
    const int min_ticks = 2 + k % 5;
    const std::vector<double> t = NiceTicks(lo, hi, min_ticks);
    ASSERT_GE(static_cast<int>(t.size()), min_ticks) << lo << " " << hi;
    const double step = t[1] - t[0];
    const double p = std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    const double m = step / p;
    EXPECT_TRUE(std::abs(m - 1) < 1e-6 || std::abs(m - 2) < 1e-6 || std::abs(m - 5) < 1e-6) << step;
    const double eps = 1e-9 * (hi - lo);
    EXPECT_GE(t.front(), lo - eps);
    EXPECT_LE(t.back(), hi + eps);
    EXPECT_LT(t.front() - step, lo + eps) << "a tick missing at the low end";
    EXPECT_GT(t.back() + step, hi - eps) << "a tick missing at the high end";
    for (size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], step, 1e-9 * step);
    EXPECT_EQ(TicksOfStep(lo, hi, step), static_cast<int>(t.size()));
    EXPECT_LT(TicksOfStep(lo, hi, NextStep(step)), min_ticks)
        << "a larger step gives enough ticks: " << lo << " " << hi;
  }
  EXPECT_EQ(NiceTicks(0, 10, 4), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_TRUE(NiceTicks(1, 1).empty());
}

TEST(SvgPlot, TickTextHasTheDecimalsOfTheStep) {
  EXPECT_EQ(TickText(0.5, 0.1), "0.5");
  EXPECT_EQ(TickText(-0.08, 0.02), "-0.08");
  EXPECT_EQ(TickText(1e-18, 0.02), "0.00");
  EXPECT_EQ(TickText(-1e-18, 0.02), "0.00") << "never -0";
  EXPECT_EQ(TickText(-20, 20), "-20");
  EXPECT_EQ(TickText(9.6000000001, 0.2), "9.6");
  EXPECT_EQ(TickText(2500, 500), "2500");
}

TEST(SvgPlot, ReducedLinesKeepEveryColumnsFirstLastLowestAndHighest) {
  std::mt19937 rng(3);
  std::normal_distribution<double> step(0.0, 1.0);
  const size_t n = 20000;
  std::vector<double> x(n), y(n);
  double v = 0;
  for (size_t i = 0; i < n; ++i) {
    x[i] = 10.0 * static_cast<double>(i) / (n - 1);
    y[i] = v += step(rng);
  }
  const int columns = 700;
  const std::vector<size_t> kept = ReduceToColumns(x, y, 0.0, 10.0, columns);
  EXPECT_LE(kept.size(), 4u * columns);
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
  EXPECT_EQ(std::adjacent_find(kept.begin(), kept.end()), kept.end()) << "an index twice";
  // Per column, computed here from all samples.
  const auto column = [&](size_t i) {
    return std::min(columns - 1, static_cast<int>(std::floor(x[i] / 10.0 * columns)));
  };
  std::vector<bool> is_kept(n, false);
  for (const size_t k : kept) is_kept[k] = true;
  for (size_t i = 0; i < n;) {
    size_t j = i, lo = i, hi = i;
    while (j < n && column(j) == column(i)) {
      if (y[j] < y[lo]) lo = j;
      if (y[j] > y[hi]) hi = j;
      ++j;
    }
    EXPECT_TRUE(is_kept[i] && is_kept[j - 1] && is_kept[lo] && is_kept[hi]) << "column " << column(i);
    i = j;
  }
}

using Frame = test::SvgFrame;
const auto Frames = test::SvgFrames;

// The points of each polyline, in order.
std::vector<std::vector<std::pair<double, double>>> Polylines(const std::string& svg) {
  std::vector<std::vector<std::pair<double, double>>> lines;
  for (const std::string& p : test::SvgElements(svg, "polyline")) lines.push_back(test::SvgPoints(p));
  return lines;
}

TEST(SvgPlot, SamplesLandWhereTheirDataAre) {
  PlotFigure f;
  f.title = "a < b & c";
  f.xlabel = "t [s]";
  PlotAxes a;
  a.ylabel = "e [mm]";
  PlotSeries s;
  for (int i = 0; i <= 60; ++i) {
    s.x.push_back(2.0 + 0.05 * i);
    s.y.push_back(3.0 * std::sin(0.3 * i) - 1.0);
  }
  a.series.push_back(s);
  f.axes.push_back(a);
  const std::string svg = SvgFigure(f);
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
  EXPECT_NE(svg.find(">a &lt; b &amp; c</text>"), std::string::npos) << "the title, escaped";
  const std::vector<Frame> frames = Frames(svg);
  ASSERT_EQ(frames.size(), 1u);
  const auto lines = Polylines(svg);
  ASSERT_EQ(lines.size(), 1u);
  ASSERT_EQ(lines[0].size(), s.x.size()) << "a short line keeps every sample";
  // The axes span the data with 2 % (x) and 5 % (y) of margin on each side.
  const auto [xmin, xmax] = std::minmax_element(s.x.begin(), s.x.end());
  const auto [ymin, ymax] = std::minmax_element(s.y.begin(), s.y.end());
  const double x0 = *xmin - 0.02 * (*xmax - *xmin), x1 = *xmax + 0.02 * (*xmax - *xmin);
  const double y0 = *ymin - 0.05 * (*ymax - *ymin), y1 = *ymax + 0.05 * (*ymax - *ymin);
  const Frame& fr = frames[0];
  for (size_t i = 0; i < s.x.size(); ++i) {
    // 0.06 px: the document writes a tenth of a pixel.
    EXPECT_NEAR(lines[0][i].first, fr.x + (s.x[i] - x0) / (x1 - x0) * fr.w, 0.06) << i;
    EXPECT_NEAR(lines[0][i].second, fr.y + fr.h - (s.y[i] - y0) / (y1 - y0) * fr.h, 0.06) << i;
  }
}

TEST(SvgPlot, LongLinesAreReducedAndKeepTheirExtremes) {
  PlotFigure f;
  PlotAxes a;
  PlotSeries s;
  const size_t n = 100000;
  for (size_t i = 0; i < n; ++i) {
    s.x.push_back(0.001 * static_cast<double>(i));
    s.y.push_back(std::sin(0.001 * static_cast<double>(i) * 37.0) * (1.0 + 0.00001 * static_cast<double>(i)));
  }
  a.series.push_back(s);
  f.axes.push_back(a);
  const std::string svg = SvgFigure(f);
  const std::vector<Frame> frames = Frames(svg);
  ASSERT_EQ(frames.size(), 1u);
  const auto lines = Polylines(svg);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_LE(lines[0].size(), 4 * static_cast<size_t>(frames[0].w) + 4);
  EXPECT_LT(svg.size(), 200000u);
  // The highest and lowest points of the line are the data's: the top and bottom margins of 5 %.
  double top = 1e9, bottom = -1e9;
  for (const auto& p : lines[0]) {
    top = std::min(top, p.second);
    bottom = std::max(bottom, p.second);
  }
  const double margin = frames[0].h * 0.05 / 1.1;
  EXPECT_NEAR(top, frames[0].y + margin, 0.06);
  EXPECT_NEAR(bottom, frames[0].y + frames[0].h - margin, 0.06);
}

// Two columns, the right one logarithmic: its samples land at log10(x) mapped through its own frame, its
// ticks are the decades, and the left column keeps its linear axis.
TEST(SvgPlot, ColumnsHaveTheirOwnAxesAndLogAxesMapDecades) {
  PlotFigure f;
  f.columns = 2;
  PlotAxes lin, log;
  PlotSeries a, b;
  for (int i = 0; i <= 20; ++i) {
    a.x.push_back(i);
    a.y.push_back(0.5 * i);
    b.x.push_back(0.1 * std::pow(10.0, 0.15 * i));  // 0.1 to 100
    b.y.push_back(-2.0 * i);
  }
  lin.series.push_back(a);
  log.series.push_back(b);
  log.log_x = true;
  f.axes = {lin, log};
  const std::string svg = SvgFigure(f);
  const std::vector<Frame> frames = Frames(svg);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_GT(frames[1].x, frames[0].x + frames[0].w) << "side by side";
  const auto lines = Polylines(svg);
  ASSERT_EQ(lines.size(), 2u);
  // Log column: the x range is [log10 0.1, log10 100] with 2 % margins, in log units.
  const double l0 = -1.0 - 0.02 * 3.0, l1 = 2.0 + 0.02 * 3.0;
  for (size_t i = 0; i < b.x.size(); ++i)
    EXPECT_NEAR(lines[1][i].first, frames[1].x + (std::log10(b.x[i]) - l0) / (l1 - l0) * frames[1].w, 0.06) << i;
  // Linear column: [0, 20] with 2 % margins.
  for (size_t i = 0; i < a.x.size(); ++i)
    EXPECT_NEAR(lines[0][i].first, frames[0].x + (a.x[i] + 0.4) / 20.8 * frames[0].w, 0.06) << i;
  // The decades label the log axis.
  for (const char* t : {">0.1</text>", ">1</text>", ">10</text>", ">100</text>"})
    EXPECT_NE(svg.find(t), std::string::npos) << t;
}

// A figure of one axes with one series.
std::string OneSeries(PlotAxes a, const PlotSeries& s) {
  a.series.push_back(s);
  PlotFigure f;
  f.axes.push_back(a);
  return SvgFigure(f);
}

// A logarithmic y axis: samples at log10(y) through the frame (5 % margins in log units), decades as
// labels, and non-positive values left out as gaps.
TEST(SvgPlot, LogYAxisMapsTheLogarithm) {
  PlotAxes a;
  a.log_y = true;
  PlotSeries s;
  s.x = {1, 2, 3, 4, 5};
  s.y = {0.001, 0.01, 0.1, 1.0, 0.0};
  const std::string svg = OneSeries(a, s);
  const std::vector<Frame> frames = Frames(svg);
  ASSERT_EQ(frames.size(), 1u);
  const auto lines = Polylines(svg);
  ASSERT_EQ(lines.size(), 1u);
  ASSERT_EQ(lines[0].size(), 4u) << "y = 0 has no place on a log axis";
  const double l0 = -3.0 - 0.05 * 3.0, l1 = 0.0 + 0.05 * 3.0;
  const Frame& fr = frames[0];
  for (size_t i = 0; i < 4; ++i)
    EXPECT_NEAR(lines[0][i].second, fr.y + fr.h - (std::log10(s.y[i]) - l0) / (l1 - l0) * fr.h, 0.06) << i;
  for (const char* t : {">0.001</text>", ">0.01</text>", ">0.1</text>", ">1</text>"})
    EXPECT_NE(svg.find(t), std::string::npos) << t;
}

// Less than a decade on a log axis: no decade to label, so 1-2-5 ticks do, still at their logarithm.
TEST(SvgPlot, LogYAxisWithinADecadeHasOneTwoFiveLabels) {
  PlotAxes a;
  a.log_y = true;
  PlotSeries s;
  s.x = {0, 1, 2};
  s.y = {2.0, 3.0, 6.0};
  const std::string svg = OneSeries(a, s);
  const Frame fr = Frames(svg).at(0);
  const double l0 = std::log10(2.0) - 0.05 * std::log10(3.0), l1 = std::log10(6.0) + 0.05 * std::log10(3.0);
  int labels = 0;
  for (const std::string& t : test::SvgElements(svg, "text")) {
    const size_t close = svg.find("</text>", svg.find(t));
    const std::string value = svg.substr(svg.find(t) + t.size(), close - svg.find(t) - t.size());
    if (test::SvgAttr(t, "x").empty() || std::stod(test::SvgAttr(t, "x")) >= fr.x) continue;  // y labels only
    const double v = std::stod(value);
    ++labels;
    // A label sits 5 px below its tick's line (the text's baseline): at log10(v) through the frame.
    EXPECT_NEAR(std::stod(test::SvgAttr(t, "y")) - 5, fr.y + fr.h - (std::log10(v) - l0) / (l1 - l0) * fr.h, 0.06)
        << value;
  }
  EXPECT_GE(labels, 2);
}

// A band: one polygon under the line, along band_high forwards and band_low backwards.
TEST(SvgPlot, BandsAreFilledUnderTheirLine) {
  PlotSeries s;
  s.x = {0, 1, 2, 3};
  s.y = {1.0, 2.0, 1.5, 3.0};
  s.band_low = {0.5, 1.5, 1.0, 2.0};
  s.band_high = {1.5, 2.5, 2.5, 4.0};
  s.color = "#ff7f0e";
  s.style = PlotSeries::Style::kDotted;
  const std::string svg = OneSeries(PlotAxes{}, s);
  const auto polygons = test::SvgElements(svg, "polygon");
  ASSERT_EQ(polygons.size(), 1u);
  EXPECT_LT(svg.find("<polygon"), svg.find("<polyline")) << "under the line";
  EXPECT_EQ(test::SvgAttr(polygons[0], "fill"), "#ff7f0e");
  const auto band = test::SvgPoints(polygons[0]);
  const auto line = Polylines(svg).at(0);
  ASSERT_EQ(band.size(), 8u);
  ASSERT_EQ(line.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(band[i].first, line[i].first);
    EXPECT_DOUBLE_EQ(band[7 - i].first, line[i].first);
    EXPECT_LT(band[i].second, line[i].second) << "band_high above the line (smaller y)";
    EXPECT_GT(band[7 - i].second, line[i].second) << "band_low below it";
  }
  // The axis spans the band, not only the line: its top and bottom are band_high's and band_low's.
  const Frame fr = Frames(svg).at(0);
  EXPECT_NEAR(band[3].second, fr.y + fr.h * 0.05 / 1.1, 0.06);
  EXPECT_NEAR(band[7].second, fr.y + fr.h - fr.h * 0.05 / 1.1, 0.06);
  EXPECT_NE(test::SvgElements(svg, "polyline").at(0).find("stroke-dasharray=\"1.5,2.5\""), std::string::npos);
}

// kBest puts the legend where it covers no line: two lines along the top and the bottom of the axes leave
// the middle free; the box then lies between them, crossing neither (checked along each segment).
TEST(SvgPlot, TheBestLegendPlaceCoversNoLine) {
  PlotFigure f;
  PlotAxes a;
  a.legend = true;
  a.legend_corner = PlotAxes::Corner::kBest;
  PlotSeries top, bottom;
  top.x = bottom.x = {0.0, 10.0};
  top.y = {10.0, 10.0};
  bottom.y = {0.0, 0.0};
  top.label = "a line along the top";
  bottom.label = "and one along the bottom";
  a.series = {top, bottom};
  f.axes.push_back(a);
  const std::string svg = SvgFigure(f);
  std::vector<std::string> boxes;
  for (const std::string& r : test::SvgElements(svg, "rect"))
    if (test::SvgAttr(r, "stroke") == "#cccccc") boxes.push_back(r);
  ASSERT_EQ(boxes.size(), 1u);
  const double bx = std::stod(test::SvgAttr(boxes[0], "x")), by = std::stod(test::SvgAttr(boxes[0], "y"));
  const double bw = std::stod(test::SvgAttr(boxes[0], "width")), bh = std::stod(test::SvgAttr(boxes[0], "height"));
  for (const auto& line : Polylines(svg))
    for (size_t i = 1; i < line.size(); ++i)
      for (double t = 0; t <= 1.0; t += 0.001) {
        const double u = line[i - 1].first + t * (line[i].first - line[i - 1].first);
        const double v = line[i - 1].second + t * (line[i].second - line[i - 1].second);
        EXPECT_FALSE(u >= bx && u <= bx + bw && v >= by && v <= by + bh) << u << "," << v << " under the legend";
      }
  // A fixed corner is kept as asked, covering or not.
  a.legend_corner = PlotAxes::Corner::kUpperLeft;
  f.axes = {a};
  const std::string fixed = SvgFigure(f);
  const Frame fr = Frames(fixed).at(0);
  for (const std::string& r : test::SvgElements(fixed, "rect"))
    if (test::SvgAttr(r, "stroke") == "#cccccc") {
      EXPECT_NEAR(std::stod(test::SvgAttr(r, "x")), fr.x + 8, 0.06);
      EXPECT_NEAR(std::stod(test::SvgAttr(r, "y")), fr.y + 8, 0.06);
    }
}

// kBest keeps the legend off the zero line, the vertical lines and their labels too: with a line along
// the bottom only, the upper right corner would do; a vertical line near the right edge (labelled) and a
// zero line across the middle of the height push the box to the upper left, clear of all three.
TEST(SvgPlot, TheBestLegendPlaceAvoidsTheZeroAndVerticalLines) {
  PlotFigure f;
  PlotAxes a;
  a.legend = true;
  a.legend_corner = PlotAxes::Corner::kBest;
  PlotSeries bottom;
  bottom.x = {0.0, 10.0};
  bottom.y = {-10.0, -10.0};
  bottom.label = "a line along the bottom";
  PlotSeries top;  // the axes' range up to +10, so that y = 0 lies in the middle
  top.x = {0.0};
  top.y = {10.0};
  top.style = PlotSeries::Style::kCircles;
  a.series = {bottom, top};
  auto legend_box = [](const std::string& svg) {
    for (const std::string& r : test::SvgElements(svg, "rect"))
      if (test::SvgAttr(r, "stroke") == "#cccccc")
        return std::array<double, 4>{std::stod(test::SvgAttr(r, "x")), std::stod(test::SvgAttr(r, "y")),
                                     std::stod(test::SvgAttr(r, "width")), std::stod(test::SvgAttr(r, "height"))};
    return std::array<double, 4>{};
  };
  f.axes = {a};
  const Frame fr = Frames(SvgFigure(f)).at(0);
  const std::array<double, 4> plain = legend_box(SvgFigure(f));
  EXPECT_GT(plain[0], fr.x + fr.w / 2) << "without the vertical line the legend sits on the right";
  a.vlines = {9.0};
  a.vline_labels = {"switch"};
  a.zero_line = true;
  f.axes = {a};
  const std::string svg = SvgFigure(f);
  const std::array<double, 4> b = legend_box(svg);
  double u_vline = -1, v_zero = -1;  // where the SVG draws them
  for (const std::string& l : test::SvgElements(svg, "line")) {
    if (test::SvgAttr(l, "stroke-dasharray") == "1.5,2") u_vline = std::stod(test::SvgAttr(l, "x1"));
    if (test::SvgAttr(l, "stroke-width") == "0.5") v_zero = std::stod(test::SvgAttr(l, "y1"));
  }
  ASSERT_GT(u_vline, fr.x + fr.w / 2);
  ASSERT_NEAR(v_zero, fr.y + fr.h / 2, fr.h / 10);
  EXPECT_TRUE(b[0] + b[2] < u_vline || b[0] > u_vline + 60) << "the legend box lies on the vertical line or its label";
  EXPECT_TRUE(b[1] + b[3] < v_zero || b[1] > v_zero) << "the legend box lies on the zero line";
}

TEST(SvgPlot, GapsBreakTheLine) {
  PlotFigure f;
  PlotAxes a;
  PlotSeries s;
  s.x = {0, 1, 2, 3, 4, 5};
  s.y = {0, 1, std::nan(""), 3, 4, 5};
  a.series.push_back(s);
  f.axes.push_back(a);
  const auto lines = Polylines(SvgFigure(f));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].size(), 2u);
  EXPECT_EQ(lines[1].size(), 3u);
}

// Labels come from file names and users' fields: whatever bytes they hold, the document is XML (read here by
// Python's parser, an independent one), each character XML cannot hold shown as U+FFFD, the others kept.
TEST(SvgPlot, AnyBytesInALabelMakeValidXml) {
  PlotFigure f;
  f.title = std::string("run \xff\xfe of \x01\x1b[31m") + "\xed\xa0\x80" + "\xef\xbf\xbe" + "\xc0\xaf";
  PlotAxes a;
  a.ylabel = "\xce\xbd [\xc2\xb5m] \xf0\x9f\x93\x88";  // "nu [um]" with a 4-byte character
  PlotSeries s;
  s.x = {0, 1};
  s.y = {0, 1};
  s.label = std::string("cut \xe2\x82");  // a sequence cut short at the end
  a.series.push_back(s);
  a.legend = true;
  f.axes.push_back(a);
  const std::string svg = SvgFigure(f);
  const std::string path = ::testing::TempDir() + "/mrvs_svg_any_bytes_" + std::to_string(::getpid()) + ".svg";
  { std::ofstream(path, std::ios::binary) << svg; }
  std::string out;
  const ChildProcess c = RunCaptured(
      "python3", {"/usr/bin/python3", "-c", "import sys, xml.dom.minidom; xml.dom.minidom.parse(sys.argv[1])", path},
      &out);
  std::remove(path.c_str());
  EXPECT_TRUE(c.ok()) << c.last_line;
  const std::string fffd = "\xef\xbf\xbd";
  EXPECT_NE(svg.find("run " + fffd + fffd + " of " + fffd + fffd + "[31m"), std::string::npos) << "bytes, controls";
  EXPECT_NE(svg.find("\xce\xbd [\xc2\xb5m] \xf0\x9f\x93\x88"), std::string::npos) << "UTF-8 kept";
  EXPECT_NE(svg.find("cut " + fffd + fffd + "</text>"), std::string::npos);
}

}  // namespace
}  // namespace mrvs::io
