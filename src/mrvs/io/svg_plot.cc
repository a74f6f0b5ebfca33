#include "mrvs/io/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <tuple>
#include <vector>

#include <fmt/core.h>

#include "mrvs/io/json.h"

namespace mrvs::io {

namespace {

// The length of the UTF-8 sequence at s[i] that encodes a character XML 1.0 allows (RFC 3629: shortest
// form, no surrogates, at most U+10FFFF; neither a C0 control but tab, newline and return, nor U+FFFE or
// U+FFFF); 0 for anything else.
size_t XmlCharLength(const std::string& s, size_t i) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return c >= 0x20 || c == '\t' || c == '\n' || c == '\r' ? 1 : 0;
  const size_t n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 ? 2 : 0;
  if (n == 0 || c > 0xF4 || i + n > s.size()) return 0;
  uint32_t cp = c & (0xFF >> (n + 1));
  for (size_t k = 1; k < n; ++k) {
    if ((b(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b(i + k) & 0x3F);
  }
  const uint32_t least[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < least[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF) || cp == 0xFFFE || cp == 0xFFFF) return 0;
  return n;
}

// Text for the document: the markup's characters escaped, and whatever XML cannot hold (bytes that are not
// UTF-8, control characters: a label from a file name or a user's field) as U+FFFD.
std::string Escaped(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size();) {
    const size_t n = XmlCharLength(text, i);
    if (n == 0) {
      out += "\xEF\xBF\xBD";  // U+FFFD
      ++i;
      continue;
    }
    switch (text[i]) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out.append(text, i, n);
    }
    i += n;
  }
  return out;
}

// A coordinate in the document: a tenth of a pixel is below what a screen shows.
std::string Px(double v) { return fmt::format("{:.1f}", v); }

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
  // The range with a margin of `fraction` of its width on each side; a single value gets a width.
  Range Padded(double fraction) const {
    if (empty()) return {-1.0, 1.0};
    double l = lo, h = hi;
    if (h - l <= 0.0) {
      const double half = l == 0.0 ? 1.0 : std::abs(l) * 0.1;
      return {l - half, h + half};
    }
    const double pad = (h - l) * fraction;
    return {l - pad, h + pad};
  }
};

double Step(const std::vector<double>& ticks) { return ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0; }

bool IsMarker(PlotSeries::Style s) {
  return s != PlotSeries::Style::kLine && s != PlotSeries::Style::kDashed && s != PlotSeries::Style::kDotted;
}

// One marker at (x, y) in `color`: hollow shapes of about 8 px, or a dot.
std::string Marker(PlotSeries::Style style, double x, double y, const std::string& color) {
  const std::string stroke = fmt::format("fill=\"none\" stroke=\"{}\" stroke-width=\"1.2\"", color);
  switch (style) {
    case PlotSeries::Style::kDots:
      return fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"1.8\" fill=\"{}\"/>", Px(x), Px(y), color);
    case PlotSeries::Style::kSquares:
      return fmt::format("<rect x=\"{}\" y=\"{}\" width=\"7\" height=\"7\" {}/>", Px(x - 3.5), Px(y - 3.5), stroke);
    case PlotSeries::Style::kDiamonds:
      return fmt::format("<polygon points=\"{},{} {},{} {},{} {},{}\" {}/>", Px(x), Px(y - 5), Px(x + 5), Px(y), Px(x),
                         Px(y + 5), Px(x - 5), Px(y), stroke);
    case PlotSeries::Style::kCrosses:
      return fmt::format("<path d=\"M{} {}L{} {}M{} {}L{} {}\" {}/>", Px(x - 4.5), Px(y - 4.5), Px(x + 4.5),
                         Px(y + 4.5), Px(x - 4.5), Px(y + 4.5), Px(x + 4.5), Px(y - 4.5), stroke);
    case PlotSeries::Style::kPluses:
      return fmt::format("<path d=\"M{} {}L{} {}M{} {}L{} {}\" {}/>", Px(x - 6), Px(y), Px(x + 6), Px(y), Px(x),
                         Px(y - 6), Px(x), Px(y + 6), stroke);
    default:
      return fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"4\" {}/>", Px(x), Px(y), stroke);
  }
}

// Width of a text in pixels, estimated (the browser chooses the font): 0.6 of the font size per character.
double TextWidth(const std::string& text, double font_px) { return 0.6 * font_px * static_cast<double>(text.size()); }

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int min_ticks) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  min_ticks = std::max(min_ticks, 2);
  const int k = static_cast<int>(std::floor(std::log10((hi - lo) / min_ticks)));
  for (int e = k + 1; e >= k - 1 && ticks.empty(); --e) {
    for (const double m : {5.0, 2.0, 1.0}) {
      const double step = m * std::pow(10.0, e);
      const double first = std::ceil(lo / step - 1e-9);
      const double last = std::floor(hi / step + 1e-9);
      if (last - first + 1 >= min_ticks) {
        for (double i = first; i <= last; ++i) ticks.push_back(i * step);
        break;
      }
    }
  }
  return ticks;
}

std::string TickText(double value, double step) {
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  value = std::round(value / step) * step;
  std::string text = fmt::format("{:.{}f}", value, decimals);
  if (text.find_first_not_of("-0.") == std::string::npos && text[0] == '-') text.erase(0, 1);  // not "-0"
  return text;
}

std::vector<size_t> ReduceToColumns(const std::vector<double>& x, const std::vector<double>& y, double x0, double x1,
                                    int columns) {
  std::vector<size_t> kept;
  const size_t n = std::min(x.size(), y.size());
  if (n == 0) return kept;
  const double scale = x1 > x0 ? columns / (x1 - x0) : 0.0;
  const auto column = [&](size_t i) {
    return std::clamp(static_cast<long>(std::floor((x[i] - x0) * scale)), 0L, static_cast<long>(columns) - 1);
  };
  size_t i = 0;
  while (i < n) {
    if (!std::isfinite(y[i])) {  // a gap in the line: kept, so that the line breaks there
      kept.push_back(i++);
      continue;
    }
    const long c = column(i);
    size_t lo = i, hi = i, last = i;
    for (size_t j = i + 1; j < n && std::isfinite(y[j]) && column(j) == c; ++j) {
      if (y[j] < y[lo]) lo = j;
      if (y[j] > y[hi]) hi = j;
      last = j;
    }
    size_t group[4] = {i, lo, hi, last};
    std::sort(group, group + 4);
    for (const size_t g : group)
      if (kept.empty() || kept.back() != g) kept.push_back(g);
    i = last + 1;
  }
  return kept;
}

namespace {

// One axis (the x axis of a column of axes, or the y axis of one): linear or logarithmic, its range and
// ticks, and the mapping to [0, 1] of its length.
struct Axis {
  bool log = false;
  double lo = 0, hi = 1;      // in data units (log: both positive)
  std::vector<double> ticks;  // labelled
  std::vector<double> minor;  // grid lines only (log: 2..9 times each decade)
  double step = 1;            // of the labelled ticks (linear), for their text
  double Fraction(double v) const {
    if (log) return (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
    return (v - lo) / (hi - lo);
  }
  double Map(double x, double left, double width) const { return left + Fraction(x) * width; }
  bool Shows(double x) const { return std::isfinite(x) && (!log || x > 0); }
  std::string Text(double t) const {
    if (!log || !decades) return TickText(t, step);
    const int e = static_cast<int>(std::lround(std::log10(t)));
    return TickText(t, std::pow(10.0, std::min(e, 0)));
  }
  bool decades = true;  // log: the labelled ticks are decades (else 1-2-5 ticks of `step`)
};

// The axis over `values` (a log axis: the positive ones), padded by `pad` of its width on each side; or
// exactly [lo, hi] when both are finite (and, for a log axis, positive).
Axis MakeAxis(bool log, const std::vector<double>& values, double pad, int min_ticks, double lo = NAN,
              double hi = NAN) {
  Axis x;
  x.log = log;
  Range r;
  for (const double v : values)
    if (!log || v > 0) r.Add(log ? std::log10(v) : v);
  Range padded = r.Padded(pad);
  if (std::isfinite(lo) && std::isfinite(hi) && hi > lo && (!log || lo > 0))
    padded = log ? Range{std::log10(lo), std::log10(hi)} : Range{lo, hi};
  if (!log) {
    x.lo = padded.lo;
    x.hi = padded.hi;
    x.ticks = NiceTicks(x.lo, x.hi, min_ticks);
    x.step = Step(x.ticks);
    return x;
  }
  x.lo = std::pow(10.0, padded.lo);
  x.hi = std::pow(10.0, padded.hi);
  for (int e = static_cast<int>(std::floor(padded.lo)); e <= static_cast<int>(std::ceil(padded.hi)); ++e) {
    const double decade = std::pow(10.0, e);
    if (decade >= x.lo * (1 - 1e-9) && decade <= x.hi * (1 + 1e-9)) x.ticks.push_back(decade);
    for (int m = 2; m <= 9; ++m)
      if (m * decade >= x.lo && m * decade <= x.hi) x.minor.push_back(m * decade);
  }
  if (x.ticks.size() < 2) {  // within about a decade: 1-2-5 ticks label it, the minor lines stay
    x.decades = false;
    x.ticks = NiceTicks(x.lo, x.hi, 3);
    x.step = Step(x.ticks);
  }
  return x;
}

Axis MakeXAxis(const std::vector<const PlotAxes*>& column) {
  // Only each series' extremes of what the axis shows (finite, and positive on a logarithmic axis): the
  // axis is made from the range of the values.
  const bool log = !column.empty() && column.front()->log_x;
  std::vector<double> xs;
  for (const PlotAxes* a : column)
    for (const PlotSeries& s : a->series) {
      Range r;
      for (const double v : s.x)
        if (!log || v > 0) r.Add(v);
      if (!r.empty()) xs.insert(xs.end(), {r.lo, r.hi});
    }
  if (column.empty()) return MakeAxis(false, xs, 0.02, 5);
  return MakeAxis(column.front()->log_x, xs, 0.02, 5, column.front()->x_lo, column.front()->x_hi);
}

}  // namespace

namespace {

// Where a figure's axes go: the margins, the gaps between rows and columns, each axes' size.
struct Layout {
  size_t columns = 1, rows = 1;
  double left = 86, right = 20, col_gap = 100, bottom = 56, top = 15, gap = 16;
  double aw = 0, ah = 0;  // each axes' width and height
};

Layout MakeLayout(const PlotFigure& f) {
  Layout l;
  const size_t n = std::max<size_t>(f.axes.size(), 1);
  l.columns = static_cast<size_t>(std::clamp(f.columns, 1, static_cast<int>(n)));
  l.rows = (n + l.columns - 1) / l.columns;
  bool titled_below_first_row = false, titled_first_row = false;
  for (size_t i = 0; i < f.axes.size(); ++i)
    if (!f.axes[i].title.empty()) (i < l.columns ? titled_first_row : titled_below_first_row) = true;
  l.top = (f.title.empty() ? 15 : 40) + (titled_first_row ? 22 : 0);
  l.gap = (titled_below_first_row ? 40 : 16) + (f.share_x ? 0 : 46);
  l.aw =
      (f.width_px - l.left - l.right - l.col_gap * static_cast<double>(l.columns - 1)) / static_cast<double>(l.columns);
  l.ah = (f.height_px - l.top - l.bottom - l.gap * static_cast<double>(l.rows - 1)) / static_cast<double>(l.rows);
  return l;
}

// The x axes: one per column when the axes of a column share theirs, else one per axes.
std::vector<Axis> MakeXAxes(const PlotFigure& f, size_t columns) {
  std::vector<Axis> x_axes;
  if (f.share_x) {
    for (size_t c = 0; c < columns; ++c) {
      std::vector<const PlotAxes*> column;
      for (size_t i = c; i < f.axes.size(); i += columns) column.push_back(&f.axes[i]);
      x_axes.push_back(MakeXAxis(column));
    }
  } else {
    for (const PlotAxes& a : f.axes) x_axes.push_back(MakeXAxis({&a}));
  }
  return x_axes;
}

// The y axis is made from the range of what is shown: each series' extremes (finite, and positive on a
// logarithmic axis) stand for all its values.
Axis MakeYAxis(const PlotAxes& a, const Axis& xa) {
  std::vector<double> yvalues;
  for (const PlotSeries& s : a.series) {
    Range r;
    const auto add = [&](double v) {
      if (!a.log_y || v > 0) r.Add(v);
    };
    for (size_t k = 0; k < std::min(s.x.size(), s.y.size()); ++k) {
      if (!xa.Shows(s.x[k])) continue;
      add(s.y[k]);
      if (k < s.band_low.size() && k < s.band_high.size()) {
        add(s.band_low[k]);
        add(s.band_high[k]);
      }
    }
    if (!r.empty()) yvalues.insert(yvalues.end(), {r.lo, r.hi});
  }
  if (a.zero_line && !a.log_y) yvalues.push_back(0.0);
  return MakeAxis(a.log_y, yvalues, 0.05, 4, a.y_lo, a.y_hi);
}

// One axes on the page: its box in pixels and its two axes.
struct Box {
  double ax, at, aw, ah;  // left, top, width, height
  const Axis& xa;
  Axis ya;
  double px(double x) const { return xa.Map(x, ax, aw); }
  double py(double y) const { return at + ah - ya.Fraction(y) * ah; }
  bool Shown(size_t k, const PlotSeries& s) const { return xa.Shows(s.x[k]) && ya.Shows(s.y[k]); }
};

std::string DashOf(PlotSeries::Style style) {
  return style == PlotSeries::Style::kDashed   ? " stroke-dasharray=\"5,3\""
         : style == PlotSeries::Style::kDotted ? " stroke-dasharray=\"1.5,2.5\""
                                               : "";
}

const std::string& VlineColor(const PlotAxes& a, size_t k) {
  return k < a.vline_colors.size() ? a.vline_colors[k] : a.vline_color;
}

// The axes' title, grid lines, ticks and their labels, the axis labels (x only at the bottom of a column).
void DrawGridAndTicks(std::string& svg, const PlotAxes& a, const Box& b, size_t i, bool bottom_of_column,
                      const std::string& xlabel) {
  if (!a.title.empty())
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"13\">{}</text>\n",
                       Px(b.ax + b.aw / 2), Px(b.at - 8), Escaped(a.title));
  svg += fmt::format("<clipPath id=\"axes{}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>\n", i,
                     Px(b.ax), Px(b.at), Px(b.aw), Px(b.ah));
  if (!b.xa.minor.empty()) {
    svg += "<g stroke=\"#eeeeee\" stroke-width=\"0.6\">";
    for (const double t : b.xa.minor)
      svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>", Px(b.px(t)), Px(b.at), Px(b.at + b.ah));
    svg += "</g>\n";
  }
  if (!b.ya.minor.empty()) {
    svg += "<g stroke=\"#eeeeee\" stroke-width=\"0.6\">";
    for (const double t : b.ya.minor)
      svg += fmt::format("<line x1=\"{1}\" y1=\"{0}\" x2=\"{2}\" y2=\"{0}\"/>", Px(b.py(t)), Px(b.ax), Px(b.ax + b.aw));
    svg += "</g>\n";
  }
  svg += "<g stroke=\"#dddddd\" stroke-width=\"0.8\">";
  for (const double t : b.xa.ticks)
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>", Px(b.px(t)), Px(b.at), Px(b.at + b.ah));
  for (const double t : b.ya.ticks)
    svg += fmt::format("<line x1=\"{1}\" y1=\"{0}\" x2=\"{2}\" y2=\"{0}\"/>", Px(b.py(t)), Px(b.ax), Px(b.ax + b.aw));
  svg += "</g>\n<g text-anchor=\"end\" font-size=\"13\">";
  for (const double t : b.ya.ticks)
    svg += fmt::format("<text x=\"{}\" y=\"{}\">{}</text>", Px(b.ax - 6), Px(b.py(t) + 5), b.ya.Text(t));
  svg += "</g>\n";
  if (!a.ylabel.empty())
    svg += fmt::format("<text transform=\"translate({},{}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
                       Px(b.ax - 62), Px(b.at + b.ah / 2), Escaped(a.ylabel));
  if (!bottom_of_column) return;
  svg += "<g text-anchor=\"middle\" font-size=\"13\">";
  for (const double t : b.xa.ticks)
    svg += fmt::format("<text x=\"{}\" y=\"{}\">{}</text>", Px(b.px(t)), Px(b.at + b.ah + 18), b.xa.Text(t));
  svg += "</g>\n";
  if (!xlabel.empty())
    svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", Px(b.ax + b.aw / 2),
                       Px(b.at + b.ah + 42), Escaped(xlabel));
}

// A line series: one polyline per run of shown points (at most about four points a pixel column: what
// ReduceToColumns keeps), with its dots.
void DrawLine(std::string& svg, const PlotSeries& s, const Box& b) {
  const size_t count = std::min(s.x.size(), s.y.size());
  std::vector<size_t> idx;
  if (count > 4 * static_cast<size_t>(b.aw) && !b.xa.log && !b.ya.log) {
    idx = ReduceToColumns(s.x, s.y, b.xa.lo, b.xa.hi, static_cast<int>(b.aw));
  } else {
    idx.resize(count);
    for (size_t k = 0; k < count; ++k) idx[k] = k;
  }
  const std::string dash = DashOf(s.style);
  std::string points;
  points.reserve(12 * idx.size());  // "xxx.x,yyy.y " a point: the text grows without copies
  const auto flush = [&] {
    if (!points.empty())
      svg += fmt::format("<polyline stroke=\"{}\" stroke-width=\"{}\"{} stroke-linejoin=\"round\" points=\"{}\"/>\n",
                         s.color, s.width, dash, points);
    points.clear();
  };
  std::string dots;  // kLineDots: a dot at every sample too
  for (const size_t k : idx) {
    if (!b.Shown(k, s)) {
      flush();
      continue;
    }
    if (!points.empty()) points += ' ';
    fmt::format_to(std::back_inserter(points), "{:.1f},{:.1f}", b.px(s.x[k]), b.py(s.y[k]));
    if (s.dots) dots += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"1.8\"/>", Px(b.px(s.x[k])), Px(b.py(s.y[k])));
  }
  flush();
  if (!dots.empty()) svg += fmt::format("<g fill=\"{}\">{}</g>\n", s.color, dots);
}

// What the axes show, clipped to them: the zero line, the vertical lines, the bands under every line, the
// series; then the vertical lines' labels and the frame.
void DrawData(std::string& svg, const PlotAxes& a, const Box& b, size_t i) {
  svg += fmt::format("<g clip-path=\"url(#axes{})\" fill=\"none\">\n", i);
  if (a.zero_line && !a.log_y)
    svg += fmt::format("<line x1=\"{0}\" y1=\"{2}\" x2=\"{1}\" y2=\"{2}\" stroke=\"black\" stroke-width=\"0.5\"/>\n",
                       Px(b.ax), Px(b.ax + b.aw), Px(b.py(0.0)));
  for (size_t k = 0; k < a.vlines.size(); ++k)
    if (b.xa.Shows(a.vlines[k]))
      svg += fmt::format(
          "<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"{3}\" stroke-width=\"0.7\" "
          "stroke-dasharray=\"1.5,2\"/>\n",
          Px(b.px(a.vlines[k])), Px(b.at), Px(b.at + b.ah), VlineColor(a, k));
  for (const PlotSeries& s : a.series) {  // the bands first, under every line
    const size_t count = std::min({s.x.size(), s.band_low.size(), s.band_high.size()});
    std::string upper, lower;
    for (size_t k = 0; k < count; ++k) {
      if (!b.xa.Shows(s.x[k]) || !b.ya.Shows(s.band_low[k]) || !b.ya.Shows(s.band_high[k])) continue;
      upper += (upper.empty() ? "" : " ") + Px(b.px(s.x[k])) + "," + Px(b.py(s.band_high[k]));
      lower = Px(b.px(s.x[k])) + "," + Px(b.py(s.band_low[k])) + (lower.empty() ? "" : " ") + lower;
    }
    if (!upper.empty())
      svg += fmt::format("<polygon fill=\"{}\" fill-opacity=\"0.2\" stroke=\"none\" points=\"{} {}\"/>\n", s.color,
                         upper, lower);
  }
  for (const PlotSeries& s : a.series) {
    if (!IsMarker(s.style)) {
      DrawLine(svg, s, b);
      continue;
    }
    svg += "<g>";
    for (size_t k = 0; k < std::min(s.x.size(), s.y.size()); ++k)
      if (b.Shown(k, s)) svg += Marker(s.style, b.px(s.x[k]), b.py(s.y[k]), s.color);
    svg += "</g>\n";
  }
  svg += "</g>\n";
  if (!a.vlines.empty() && !a.vline_label.empty() && a.vline_labels.empty())
    svg += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"12\">{}</text>\n", Px(b.px(a.vlines.front()) + 4),
                       Px(b.at + 14), Escaped(a.vline_label));
  for (size_t k = 0; k < std::min(a.vlines.size(), a.vline_labels.size()); ++k)
    if (b.xa.Shows(a.vlines[k]) && !a.vline_labels[k].empty())
      svg += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"12\" fill=\"{}\">{}</text>\n", Px(b.px(a.vlines[k]) + 4),
                         Px(b.at + 14 + 14 * static_cast<double>(k)), VlineColor(a, k), Escaped(a.vline_labels[k]));
  svg += fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\" "
      "stroke-width=\"0.8\"/>\n",
      Px(b.ax), Px(b.at), Px(b.aw), Px(b.ah));
}

// The nine places of a legend box in the axes: h and v each 0 (left, top), 1 (centre) or 2 (right, bottom).
struct LegendPlaces {
  const Box& b;
  double box_w, box_h;
  std::pair<double, double> At(int h, int v) const {
    return std::make_pair(h == 0   ? b.ax + 8
                          : h == 1 ? b.ax + (b.aw - box_w) / 2
                                   : b.ax + b.aw - box_w - 8,
                          v == 0   ? b.at + 8
                          : v == 1 ? b.at + (b.ah - box_h) / 2
                                   : b.at + b.ah - box_h - 8);
  }
};

// Corner::kBest: what each place's box would cover of the lines, bands, markers, the zero line and the
// vertical lines with their labels; the fewest wins (the corners first, then the middles of the sides,
// then the centre). What the boxes could cover is traced once, each point counted for every place whose
// box holds it.
std::pair<int, int> BestLegendPlace(const PlotAxes& a, const LegendPlaces& places_of) {
  const Box& b = places_of.b;
  const double box_w = places_of.box_w, box_h = places_of.box_h;
  const int places[9][2] = {{2, 0}, {0, 0}, {0, 2}, {2, 2}, {2, 1}, {0, 1}, {1, 2}, {1, 0}, {1, 1}};
  double box_x[9], box_y[9];
  for (int p = 0; p < 9; ++p) std::tie(box_x[p], box_y[p]) = places_of.At(places[p][0], places[p][1]);
  size_t covered[9] = {};
  size_t weight = 1;  // a marker hidden counts as much as 20 points of a line
  const auto inside = [&](double u, double v) {
    for (int p = 0; p < 9; ++p)
      covered[p] += weight * (u >= box_x[p] && u <= box_x[p] + box_w && v >= box_y[p] && v <= box_y[p] + box_h);
  };
  // A line's samples and its segments between them, every 4 px; the bands' edges likewise.
  const auto trace = [&](const std::vector<double>& xs, const std::vector<double>& ys, bool joined) {
    bool have = false;
    double u0 = 0, v0 = 0;
    for (size_t k = 0; k < std::min(xs.size(), ys.size()); ++k) {
      if (!b.xa.Shows(xs[k]) || !b.ya.Shows(ys[k])) {
        have = false;
        continue;
      }
      const double u = b.px(xs[k]), v = b.py(ys[k]);
      if (have && joined) {
        const int n = static_cast<int>(std::ceil(std::hypot(u - u0, v - v0) / 4.0));
        for (int j = 1; j < n; ++j) inside(u0 + (u - u0) * j / n, v0 + (v - v0) * j / n);
      }
      inside(u, v);
      u0 = u, v0 = v, have = true;
    }
  };
  for (const PlotSeries& s : a.series) {
    const bool joined = !IsMarker(s.style);
    weight = joined ? 1 : 20;
    trace(s.x, s.y, joined);
    weight = 1;
    trace(s.x, s.band_low, true);
    trace(s.x, s.band_high, true);
  }
  // In pixels, every 4 px: the zero line across, each vertical line down, a label's text (its extent at
  // 7 px a character, 12 px high, above its baseline).
  const auto segment = [&](double u0, double v0, double u1, double v1) {
    const int n = std::max(1, static_cast<int>(std::ceil(std::hypot(u1 - u0, v1 - v0) / 4.0)));
    for (int j = 0; j <= n; ++j) inside(u0 + (u1 - u0) * j / n, v0 + (v1 - v0) * j / n);
  };
  const auto label = [&](double u, double v_base, const std::string& text) {
    const double w = 7.0 * static_cast<double>(text.size());
    for (double dv = 0; dv <= 12; dv += 4) segment(u, v_base - dv, u + w, v_base - dv);
  };
  if (a.zero_line && !a.log_y && b.ya.Shows(0.0)) segment(b.ax, b.py(0.0), b.ax + b.aw, b.py(0.0));
  for (size_t k = 0; k < a.vlines.size(); ++k) {
    if (!b.xa.Shows(a.vlines[k])) continue;
    segment(b.px(a.vlines[k]), b.at, b.px(a.vlines[k]), b.at + b.ah);
    if (k < a.vline_labels.size() && !a.vline_labels[k].empty())
      label(b.px(a.vlines[k]) + 4, b.at + 14 + 14 * static_cast<double>(k), a.vline_labels[k]);
  }
  if (!a.vlines.empty() && !a.vline_label.empty() && a.vline_labels.empty() && b.xa.Shows(a.vlines.front()))
    label(b.px(a.vlines.front()) + 4, b.at + 14, a.vline_label);
  size_t fewest = std::numeric_limits<size_t>::max();
  std::pair<int, int> best{2, 0};
  for (int p = 0; p < 9; ++p)
    if (covered[p] < fewest) {
      fewest = covered[p];
      best = {places[p][0], places[p][1]};
    }
  return best;
}

// The legend of the labelled series, in the corner asked for or the best place.
void DrawLegend(std::string& svg, const PlotAxes& a, const Box& b) {
  std::vector<const PlotSeries*> listed;
  double text_w = 0;
  for (const PlotSeries& s : a.series)
    if (!s.label.empty()) {
      listed.push_back(&s);
      text_w = std::max(text_w, TextWidth(s.label, 12));
    }
  if (listed.empty()) return;
  const double row = 18;
  const LegendPlaces places{b, text_w + 44, row * static_cast<double>(listed.size()) + 8};
  const PlotAxes::Corner c = a.legend_corner;
  std::pair<int, int> place = {c == PlotAxes::Corner::kUpperLeft || c == PlotAxes::Corner::kLowerLeft ? 0 : 2,
                               c == PlotAxes::Corner::kLowerLeft || c == PlotAxes::Corner::kLowerRight ? 2 : 0};
  if (c == PlotAxes::Corner::kBest) place = BestLegendPlace(a, places);
  const auto [bx, by] = places.At(place.first, place.second);
  svg += fmt::format(
      "<g font-size=\"12\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"white\" "
      "fill-opacity=\"0.85\" "
      "stroke=\"#cccccc\"/>\n",
      Px(bx), Px(by), Px(places.box_w), Px(places.box_h));
  for (size_t k = 0; k < listed.size(); ++k) {
    const PlotSeries& s = *listed[k];
    const double y = by + 4 + row * (static_cast<double>(k) + 0.5);
    const double x = bx + 8;
    if (IsMarker(s.style))
      svg += Marker(s.style, x + 11, y, s.color);
    else
      svg += fmt::format("<line x1=\"{0}\" y1=\"{2}\" x2=\"{1}\" y2=\"{2}\" stroke=\"{3}\" stroke-width=\"{4}\"{5}/>",
                         Px(x), Px(x + 22), Px(y), s.color, std::max(1.0, s.width), DashOf(s.style));
    svg += fmt::format("<text x=\"{}\" y=\"{}\">{}</text>\n", Px(x + 30), Px(y + 4), Escaped(s.label));
  }
  svg += "</g>\n";
}

}  // namespace

std::string SvgFigure(const PlotFigure& f) {
  const Layout l = MakeLayout(f);
  const std::vector<Axis> x_axes = MakeXAxes(f, l.columns);
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"DejaVu Sans, Arial, sans-serif\" font-size=\"14\">\n"
      "<rect width=\"{0}\" height=\"{1}\" fill=\"white\"/>\n",
      f.width_px, f.height_px);
  svg.reserve(256 * 1024);  // room for a run's whole errors.svg: it grows without copies
  if (!f.title.empty())
    svg += fmt::format("<text x=\"{}\" y=\"25\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
                       Px(l.left + (f.width_px - l.left - l.right) / 2), Escaped(f.title));
  for (size_t i = 0; i < f.axes.size(); ++i) {
    const PlotAxes& a = f.axes[i];
    const size_t row = i / l.columns, col = i % l.columns;
    const Axis& xa = x_axes[f.share_x ? col : i];
    const Box b{l.left + static_cast<double>(col) * (l.aw + l.col_gap),
                l.top + static_cast<double>(row) * (l.ah + l.gap),
                l.aw,
                l.ah,
                xa,
                MakeYAxis(a, xa)};
    const bool bottom_of_column = i + l.columns >= f.axes.size() || !f.share_x;
    DrawGridAndTicks(svg, a, b, i, bottom_of_column, !f.share_x && !a.xlabel.empty() ? a.xlabel : f.xlabel);
    DrawData(svg, a, b, i);
    if (a.legend) DrawLegend(svg, a, b);
  }
  svg += "</svg>\n";
  return svg;
}

void WriteSvgFigure(const std::string& path, const PlotFigure& figure) { WriteFileAtomic(path, SvgFigure(figure)); }

}  // namespace mrvs::io
