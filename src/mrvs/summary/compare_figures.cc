#include "mrvs/summary/compare_figures.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/io/svg_plot.h"
#include "mrvs/summary/sweep_folder.h"

namespace mrvs::summary {

namespace {

const char* Colour(size_t i) { return io::palette::Cycle(i); }

io::PlotSeries Line(const ErrorSamples& e, bool x, double from, double to, const std::string& label, size_t colour,
                    double width) {
  io::PlotSeries s;
  for (size_t i = 0; i < e.t_sec.size(); ++i)
    if (e.t_sec[i] >= from - 1e-9 && e.t_sec[i] <= to + 1e-9) {
      s.x.push_back(e.t_sec[i]);
      s.y.push_back(1e3 * (x ? e.e_x[i] : e.e_y[i]));
    }
  s.label = label;
  s.color = Colour(colour);
  s.width = width;
  return s;
}

std::string Controller(const ComparedRun& r) { return r.summary.loop ? r.summary.loop->controller : ""; }

}  // namespace

std::vector<double> RejectionPoints(const SummaryTiming& timing, double from, double to) {
  const double ty = timing.output_period_sec;
  std::set<double> marks;
  if (!(ty > 0)) return {};
  const std::vector<double> nu = timing.nu.empty() ? std::vector<double>{1.0} : timing.nu;
  for (long i = static_cast<long>(std::floor(from / ty)) - 1; i <= static_cast<long>(std::ceil(to / ty)) + 1; ++i)
    for (const double v : nu) {
      const double tk = (static_cast<double>(i) + v) * ty;
      if (tk >= from - 1e-9 && tk <= to + 1e-9) marks.insert(tk);
    }
  return {marks.begin(), marks.end()};
}

void DrawCompareFigures(const std::string& out_dir, const std::vector<ComparedRun>& runs, const std::string& name) {
  double t_end = INFINITY, t0 = 0, t_first = -INFINITY;
  for (const ComparedRun& r : runs) {
    if (r.errors.t_sec.empty()) throw RunError("the run " + r.label + " has no error samples to plot");
    t_end = std::min(t_end, r.errors.t_sec.back());
    t_first = std::max(t_first, r.errors.t_sec.front());
    if (r.summary.loop && std::isfinite(r.summary.loop->timing.base_period_sec))
      t0 = std::max(t0, r.summary.loop->timing.base_period_sec);
  }
  if (runs.empty()) throw RunError("no runs to compare");
  if (!(t0 > 0)) t0 = t_end - t_first;

  io::PlotFigure whole;
  whole.title = "Position error: " + name;
  whole.xlabel = "t [s]";
  for (const bool x : {true, false}) {
    io::PlotAxes a;
    a.ylabel = x ? "Xo - Xc [mm]" : "Yo - Yc [mm]";
    for (size_t i = 0; i < runs.size(); ++i) {
      const ComparedRun& r = runs[i];
      a.series.push_back(Line(r.errors, x, -INFINITY, INFINITY, r.label + " (" + Controller(r) + ")", i, 0.8));
      if (r.summary.loop && r.summary.loop->errors && r.summary.loop->errors->switch_instant_sec >= 0) {
        a.vlines.push_back(r.summary.loop->errors->switch_instant_sec);
        a.vline_colors.push_back(Colour(i));
        a.vline_labels.push_back(x ? "switch (" + r.label + ")" : "");
      }
    }
    a.zero_line = true;
    a.legend = x;
    a.legend_corner = io::PlotAxes::Corner::kBest;
    whole.axes.push_back(std::move(a));
  }
  io::WriteSvgFigure(InCompare(out_dir, CompareFile::kErrorsFigure), whole);

  const double from = t_end - t0;
  io::PlotFigure steady;
  steady.title = fmt::format("Steady state (last base period T0 = {} s): {}", FormatDouble(t0), name);
  steady.xlabel = "t [s]";
  for (const bool x : {true, false}) {
    io::PlotAxes a;
    a.ylabel = x ? "Xo - Xc [mm]" : "Yo - Yc [mm]";
    for (size_t i = 0; i < runs.size(); ++i) {
      const ComparedRun& r = runs[i];
      a.series.push_back(Line(r.errors, x, from, t_end, r.label + " (" + Controller(r) + ")", i, 1.0));
      const SummaryTiming timing = r.summary.loop ? r.summary.loop->timing : SummaryTiming{};
      io::PlotSeries marks;
      for (const double tk : RejectionPoints(timing, from, t_end)) {
        marks.x.push_back(tk);
        marks.y.push_back(1e3 * InterpolateAt(r.errors.t_sec, x ? r.errors.e_x : r.errors.e_y, tk));
      }
      if (marks.x.empty()) continue;
      marks.style = io::PlotSeries::Style::kCircles;
      marks.color = Colour(i);
      if (x)
        marks.label = fmt::format("{} at its rejection points (every {})", r.label,
                                  timing.M > 1 ? fmt::format("Ty/{}", timing.M) : std::string("Ty"));
      a.series.push_back(std::move(marks));
    }
    a.zero_line = true;
    a.legend = x;
    a.legend_corner = io::PlotAxes::Corner::kBest;
    steady.axes.push_back(std::move(a));
  }
  io::WriteSvgFigure(InCompare(out_dir, CompareFile::kSteadyFigure), steady);
}

}  // namespace mrvs::summary
