#include "mrvs/io/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/core.h>

#include "mrvs/io/json.h"

namespace mrvs::io {

namespace {

std::string Escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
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
        out += c;
    }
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

std::string SvgFigure(const PlotFigure& f) {
  const double W = f.width_px, H = f.height_px;
  const double left = 86, right = 20, top = f.title.empty() ? 15 : 40, bottom = 56, gap = 16;
  const size_t n = std::max<size_t>(f.axes.size(), 1);
  const double aw = W - left - right;
  const double ah = (H - top - bottom - gap * static_cast<double>(n - 1)) / static_cast<double>(n);

  Range xr;
  for (const PlotAxes& a : f.axes)
    for (const PlotSeries& s : a.series)
      for (const double v : s.x) xr.Add(v);
  const Range xs = xr.Padded(0.02);
  const std::vector<double> xticks = NiceTicks(xs.lo, xs.hi, 5);
  const auto px = [&](double x) { return left + (x - xs.lo) / (xs.hi - xs.lo) * aw; };

  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"DejaVu Sans, Arial, sans-serif\" font-size=\"14\">\n"
      "<rect width=\"{0}\" height=\"{1}\" fill=\"white\"/>\n",
      f.width_px, f.height_px);
  if (!f.title.empty())
    svg += fmt::format("<text x=\"{}\" y=\"25\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n", Px(left + aw / 2),
                       Escaped(f.title));

  for (size_t i = 0; i < f.axes.size(); ++i) {
    const PlotAxes& a = f.axes[i];
    const double at = top + static_cast<double>(i) * (ah + gap);
    Range yr;
    for (const PlotSeries& s : a.series)
      for (size_t k = 0; k < std::min(s.x.size(), s.y.size()); ++k)
        if (std::isfinite(s.x[k])) yr.Add(s.y[k]);
    if (a.zero_line) yr.Add(0.0);
    const Range ys = yr.Padded(0.05);
    const std::vector<double> yticks = NiceTicks(ys.lo, ys.hi, 4);
    const auto py = [&](double y) { return at + ah - (y - ys.lo) / (ys.hi - ys.lo) * ah; };

    svg += fmt::format("<clipPath id=\"axes{}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>\n", i,
                       Px(left), Px(at), Px(aw), Px(ah));
    // Grid and ticks.
    svg += "<g stroke=\"#dddddd\" stroke-width=\"0.8\">";
    for (const double t : xticks)
      svg += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>", Px(px(t)), Px(at), Px(at + ah));
    for (const double t : yticks)
      svg += fmt::format("<line x1=\"{1}\" y1=\"{0}\" x2=\"{2}\" y2=\"{0}\"/>", Px(py(t)), Px(left), Px(left + aw));
    svg += "</g>\n<g text-anchor=\"end\" font-size=\"13\">";
    for (const double t : yticks)
      svg += fmt::format("<text x=\"{}\" y=\"{}\">{}</text>", Px(left - 6), Px(py(t) + 5), TickText(t, Step(yticks)));
    svg += "</g>\n";
    if (!a.ylabel.empty())
      svg += fmt::format("<text transform=\"translate({},{}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
                         Px(left - 62), Px(at + ah / 2), Escaped(a.ylabel));
    if (i + 1 == f.axes.size()) {
      svg += "<g text-anchor=\"middle\" font-size=\"13\">";
      for (const double t : xticks)
        svg += fmt::format("<text x=\"{}\" y=\"{}\">{}</text>", Px(px(t)), Px(at + ah + 18), TickText(t, Step(xticks)));
      svg += "</g>\n";
      if (!f.xlabel.empty())
        svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", Px(left + aw / 2),
                           Px(at + ah + 42), Escaped(f.xlabel));
    }

    svg += fmt::format("<g clip-path=\"url(#axes{})\" fill=\"none\">\n", i);
    if (a.zero_line)
      svg += fmt::format("<line x1=\"{0}\" y1=\"{2}\" x2=\"{1}\" y2=\"{2}\" stroke=\"black\" stroke-width=\"0.5\"/>\n",
                         Px(left), Px(left + aw), Px(py(0.0)));
    for (const double v : a.vlines)
      svg += fmt::format(
          "<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"black\" stroke-width=\"0.7\" "
          "stroke-dasharray=\"1.5,2\"/>\n",
          Px(px(v)), Px(at), Px(at + ah));
    for (const PlotSeries& s : a.series) {
      const size_t count = std::min(s.x.size(), s.y.size());
      if (s.style == PlotSeries::Style::kCircles || s.style == PlotSeries::Style::kDots) {
        const bool circles = s.style == PlotSeries::Style::kCircles;
        svg += circles ? fmt::format("<g stroke=\"{}\" stroke-width=\"1\">", s.color)
                       : fmt::format("<g fill=\"{}\">", s.color);
        for (size_t k = 0; k < count; ++k)
          if (std::isfinite(s.x[k]) && std::isfinite(s.y[k]))
            svg += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"{}\"/>", Px(px(s.x[k])), Px(py(s.y[k])),
                               circles ? "4" : "1.8");
        svg += "</g>\n";
        continue;
      }
      std::vector<size_t> idx;
      if (count > 4 * static_cast<size_t>(aw)) {
        idx = ReduceToColumns(s.x, s.y, xs.lo, xs.hi, static_cast<int>(aw));
      } else {
        idx.resize(count);
        for (size_t k = 0; k < count; ++k) idx[k] = k;
      }
      const std::string dash = s.style == PlotSeries::Style::kDashed ? " stroke-dasharray=\"5,3\"" : "";
      std::string points;
      const auto flush = [&] {
        if (!points.empty())
          svg +=
              fmt::format("<polyline stroke=\"{}\" stroke-width=\"{}\"{} stroke-linejoin=\"round\" points=\"{}\"/>\n",
                          s.color, s.width, dash, points);
        points.clear();
      };
      for (const size_t k : idx) {
        if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) {
          flush();
          continue;
        }
        if (!points.empty()) points += ' ';
        points += Px(px(s.x[k])) + "," + Px(py(s.y[k]));
      }
      flush();
    }
    svg += "</g>\n";
    if (!a.vlines.empty() && !a.vline_label.empty())
      svg += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"12\">{}</text>\n", Px(px(a.vlines.front()) + 4),
                         Px(at + 14), Escaped(a.vline_label));
    svg += fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\" "
        "stroke-width=\"0.8\"/>\n",
        Px(left), Px(at), Px(aw), Px(ah));

    if (a.legend) {
      std::vector<const PlotSeries*> listed;
      double text_w = 0;
      for (const PlotSeries& s : a.series)
        if (!s.label.empty()) {
          listed.push_back(&s);
          text_w = std::max(text_w, TextWidth(s.label, 12));
        }
      if (!listed.empty()) {
        const double row = 18, box_w = text_w + 44, box_h = row * static_cast<double>(listed.size()) + 8;
        const double bx = left + aw - box_w - 8, by = at + 8;
        svg += fmt::format(
            "<g font-size=\"12\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"white\" "
            "fill-opacity=\"0.85\" "
            "stroke=\"#cccccc\"/>\n",
            Px(bx), Px(by), Px(box_w), Px(box_h));
        for (size_t k = 0; k < listed.size(); ++k) {
          const PlotSeries& s = *listed[k];
          const double y = by + 4 + row * (static_cast<double>(k) + 0.5);
          const double x = bx + 8;
          if (s.style == PlotSeries::Style::kCircles)
            svg += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"none\" stroke=\"{}\"/>", Px(x + 11), Px(y),
                               s.color);
          else if (s.style == PlotSeries::Style::kDots)
            svg += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"1.8\" fill=\"{}\"/>", Px(x + 11), Px(y), s.color);
          else
            svg += fmt::format(
                "<line x1=\"{0}\" y1=\"{2}\" x2=\"{1}\" y2=\"{2}\" stroke=\"{3}\" stroke-width=\"{4}\"{5}/>", Px(x),
                Px(x + 22), Px(y), s.color, std::max(1.0, s.width),
                s.style == PlotSeries::Style::kDashed ? " stroke-dasharray=\"5,3\"" : "");
          svg += fmt::format("<text x=\"{}\" y=\"{}\">{}</text>\n", Px(x + 30), Px(y + 4), Escaped(s.label));
        }
        svg += "</g>\n";
      }
    }
  }
  svg += "</svg>\n";
  return svg;
}

void WriteSvgFigure(const std::string& path, const PlotFigure& figure) { WriteFileAtomic(path, SvgFigure(figure)); }

}  // namespace mrvs::io
