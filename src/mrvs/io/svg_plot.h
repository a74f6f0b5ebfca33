#pragma once
// Line plots as SVG, drawn in the process that has the data: a figure of axes in rows and columns, each
// column on one shared x axis (linear, or logarithmic with ticks at the decades), each axes with its own
// y axis (linear or logarithmic), lines, markers, bands, a grid at "nice" ticks and a label, a legend and
// a title. A browser
// shows them sharp at any zoom (report.html embeds them), and drawing one takes milliseconds, where
// starting a plotting library in another process took 0.4 CPU seconds.
//
// Long lines are reduced, per pixel column of the plot, to the samples that set what that column shows:
// the first, the lowest, the highest and the last (in their order), so that a 10 000-sample line drawn
// 900 pixels wide keeps its envelope and every extreme exactly.
#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace mrvs::io {

/// The colours of every figure: a cycle that runs, cases and series take in turn (matplotlib's "tab10",
/// familiar from the plots of the field); greys and black stay named where they are used.
namespace palette {
inline constexpr std::array<const char*, 10> kCycle = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                                       "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
/// The i-th colour of the cycle (it repeats after ten).
constexpr const char* Cycle(size_t i) { return kCycle[i % kCycle.size()]; }
// The roles the figures share.
inline constexpr const char* kPipeline = kCycle[0];  // a pipeline run; the multirate controller; e_x
inline constexpr const char* kLinear = kCycle[1];    // the exact linear model; the single-rate controller; e_y
inline constexpr const char* kMarks = kCycle[3];     // values at the rejection points
}  // namespace palette

struct PlotSeries {
  /// Lines (kLine, kDashed, kDotted) or markers at the samples (the others, hollow but for kDots).
  enum class Style { kLine, kDashed, kDotted, kCircles, kDots, kSquares, kDiamonds, kCrosses, kPluses };
  std::vector<double> x, y;
  /// A band from band_low to band_high at each x (both as long as x, or empty: none), filled in the
  /// series' colour, light, under its line.
  std::vector<double> band_low, band_high;
  std::string label;  // in the legend; empty: not listed
  std::string color = palette::kCycle[0];
  Style style = Style::kLine;
  double width = 1.0;  // of a line, in pixels
  bool dots = false;   // a line: also a dot at each sample
};

struct PlotAxes {
  std::string title;  // above the axes
  std::string ylabel;
  std::string xlabel;  // under the axes, in a figure whose axes do not share x axes (else the figure's)
  bool log_x = false;  // a logarithmic x axis (ticks at the decades); the first axes of a column decides
  bool log_y = false;  // a logarithmic y axis (ticks at the decades; 1-2-5 ticks within less than one)
  /// Fixed limits of the y axis (both finite: exactly these, no margin; else from the data). x_lo, x_hi:
  /// the same for the x axis; the first axes of a column decides.
  double y_lo = std::numeric_limits<double>::quiet_NaN(), y_hi = std::numeric_limits<double>::quiet_NaN();
  double x_lo = std::numeric_limits<double>::quiet_NaN(), x_hi = std::numeric_limits<double>::quiet_NaN();
  std::vector<PlotSeries> series;
  std::vector<double> vlines;  // dotted vertical lines at these x
  std::string vline_color = "black";
  std::string vline_label;  // written beside the first of them
  /// Per vertical line (as long as vlines, or empty): its own colour, and a label beside it (one below the
  /// other from the top, in the line's colour), instead of vline_color and vline_label.
  std::vector<std::string> vline_colors, vline_labels;
  bool zero_line = false;  // a thin line at y = 0
  bool legend = false;     // the legend of this axes' labelled series, in a corner
  /// kBest: of the corners, the middles of the sides and the centre, the place where the legend's box
  /// covers the least of the lines and bands (the corners first on a tie).
  enum class Corner { kUpperRight, kUpperLeft, kLowerLeft, kLowerRight, kBest };
  Corner legend_corner = Corner::kUpperRight;
};

struct PlotFigure {
  std::string title;
  std::string xlabel;
  int width_px = 1100;
  int height_px = 660;
  int columns = 1;             // axes side by side; each column shares its x axis
  bool share_x = true;         // false: every axes has an x axis of its own, labelled under it
  std::vector<PlotAxes> axes;  // row by row, left to right
};

/// Tick positions for [lo, hi]: multiples of 1, 2 or 5 times a power of ten, the largest such step that
/// gives at least `min_ticks` ticks inside the range; every tick within [lo, hi].
std::vector<double> NiceTicks(double lo, double hi, int min_ticks = 4);
/// A tick's text, with as many decimals as the step needs ("0.5", "-1.25", "0", never "-0").
std::string TickText(double value, double step);

/// Indices of the samples of (x, y) kept for a plot `columns` pixels wide over [x0, x1]: per column the
/// first, the lowest, the highest and the last sample, in order (x increasing).
std::vector<size_t> ReduceToColumns(const std::vector<double>& x, const std::vector<double>& y, double x0, double x1,
                                    int columns);

/// The figure as an SVG document.
std::string SvgFigure(const PlotFigure& figure);
/// Writes it to `path` (whole or not at all). RunError naming the file.
void WriteSvgFigure(const std::string& path, const PlotFigure& figure);

}  // namespace mrvs::io
