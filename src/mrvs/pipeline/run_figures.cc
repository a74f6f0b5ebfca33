#include "mrvs/pipeline/run_figures.h"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/io/svg_plot.h"
#include "mrvs/summary/metrics.h"
#include "mrvs/summary/run_folder.h"

namespace mrvs::pipeline {

namespace {

constexpr const char* kPipelineColor = io::palette::kPipeline;
constexpr const char* kLinearColor = io::palette::kLinear;
constexpr const char* kPointColor = io::palette::kMarks;

std::vector<double> Millimetres(const std::vector<double>& m) {
  std::vector<double> mm(m.size());
  for (size_t i = 0; i < m.size(); ++i) mm[i] = 1e3 * m[i];
  return mm;
}

// The samples at t >= from.
summary::ErrorSamples From(const summary::ErrorSamples& e, double from) {
  summary::ErrorSamples out;
  for (size_t i = 0; i < e.t_sec.size(); ++i)
    if (e.t_sec[i] >= from - 1e-9) {
      out.t_sec.push_back(e.t_sec[i]);
      out.e_x.push_back(e.e_x[i]);
      out.e_y.push_back(e.e_y[i]);
    }
  return out;
}

io::PlotSeries Line(std::vector<double> t, const std::vector<double>& e, const char* label, const char* color,
                    io::PlotSeries::Style style, double width) {
  io::PlotSeries s;
  s.x = std::move(t);
  s.y = Millimetres(e);
  s.label = label;
  s.color = color;
  s.style = style;
  s.width = width;
  return s;
}

}  // namespace

void DrawRunFigures(const std::string& run_dir, const std::string& linear_errors_csv, const summary::RunSummary& s) {
  DrawRunFigures(run_dir, summary::ReadErrorSamples(linear_errors_csv), s);
}

void DrawRunFigures(const std::string& run_dir, const summary::ErrorSamples& lin, const summary::RunSummary& s) {
  const std::string errors_csv = summary::InRun(run_dir, summary::RunFile::kErrors);
  const summary::ErrorSamples run = summary::ReadErrorSamples(errors_csv);
  if (run.t_sec.empty()) throw RunError(errors_csv + ": no samples to plot");
  const summary::LoopFigures loop = s.loop.value_or(summary::LoopFigures{});
  const summary::SummaryTiming& timing = loop.timing;
  const double Ty = timing.output_period_sec, T0 = timing.base_period_sec;

  io::PlotFigure whole;
  whole.title = fmt::format("Position error, {} ({})", s.scenario, loop.controller);
  whole.xlabel = "t [s]";
  const bool switched = loop.errors && loop.errors->switch_instant_sec >= 0;
  for (const bool x : {true, false}) {
    io::PlotAxes a;
    a.ylabel = x ? "Xo - Xc [mm]" : "Yo - Yc [mm]";
    a.series.push_back(Line(run.t_sec, x ? run.e_x : run.e_y, "pipeline (rendered images, arm)", kPipelineColor,
                            io::PlotSeries::Style::kLine, 0.9));
    a.series.push_back(Line(lin.t_sec, x ? lin.e_x : lin.e_y, "exact linear model", kLinearColor,
                            io::PlotSeries::Style::kDashed, 0.9));
    if (switched) a.vlines.push_back(loop.errors->switch_instant_sec);
    if (x && switched) a.vline_label = "switch";
    a.legend = x;
    a.legend_corner = io::PlotAxes::Corner::kBest;
    whole.axes.push_back(std::move(a));
  }
  io::WriteSvgFigure(summary::InRun(run_dir, summary::RunFile::kErrorsFigure), whole);

  // Steady state: the last base period, with the design's rejection points.
  const double t_end = run.t_sec.back();
  const summary::ErrorSamples steady = From(run, t_end - T0);
  const summary::ErrorSamples lin_steady = lin.t_sec.empty() ? lin : From(lin, lin.t_sec.back() - T0);
  std::vector<double> marks;
  if (Ty > 0 && T0 > 0) {
    const long i0 = static_cast<long>(std::ceil((t_end - T0) / Ty - 1e-9));
    const long i1 = static_cast<long>(std::floor(t_end / Ty + 1e-9));
    for (long i = i0; i < i1; ++i)
      for (const double v : timing.nu) {
        const double tk = (static_cast<double>(i) + v) * Ty;
        if (tk <= t_end + 1e-9) marks.push_back(tk);
      }
  }
  io::PlotFigure last;
  last.title = fmt::format(
      "Steady state (last base period): markers at the rejection points t = i Ty + nu_k Ty (every {}), where the "
      "design's error is zero",
      timing.M > 1 ? fmt::format("Ty/{}", timing.M) : "Ty");
  last.xlabel = "t [s]";
  for (const bool x : {true, false}) {
    io::PlotAxes a;
    a.ylabel = x ? "Xo - Xc [mm]" : "Yo - Yc [mm]";
    a.series.push_back(Line(steady.t_sec, x ? steady.e_x : steady.e_y, "pipeline (rendered images, arm)",
                            kPipelineColor, io::PlotSeries::Style::kLine, 1.0));
    a.series.push_back(Line(lin_steady.t_sec, x ? lin_steady.e_x : lin_steady.e_y, "exact linear model", kLinearColor,
                            io::PlotSeries::Style::kDashed, 1.0));
    if (!marks.empty()) {
      std::vector<double> at_run, at_lin;
      for (const double tk : marks) {
        at_run.push_back(summary::InterpolateAt(run.t_sec, x ? run.e_x : run.e_y, tk));
        at_lin.push_back(summary::InterpolateAt(lin.t_sec, x ? lin.e_x : lin.e_y, tk));
      }
      a.series.push_back(
          Line(marks, at_run, "pipeline at the rejection points", kPointColor, io::PlotSeries::Style::kCircles, 1.0));
      a.series.push_back(
          Line(marks, at_lin, "linear model at the rejection points", "black", io::PlotSeries::Style::kDots, 1.0));
    }
    a.zero_line = true;
    a.legend = x;
    a.legend_corner = io::PlotAxes::Corner::kBest;
    last.axes.push_back(std::move(a));
  }
  io::WriteSvgFigure(summary::InRun(run_dir, summary::RunFile::kErrorsSteadyFigure), last);
}

}  // namespace mrvs::pipeline
