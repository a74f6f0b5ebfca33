#include "mrvs/experiment/sweep_figures.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <system_error>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/experiment/sweep.h"
#include "mrvs/io/svg_plot.h"
#include "mrvs/summary/sweep_folder.h"

namespace mrvs::experiment {

namespace {

namespace fs = std::filesystem;

// Colours of successive lines (the common tab10 cycle).

// A value of a swept key as a number; false when it is not one (a categorical key such as controller.type).
bool Number(const std::string& text, double* v) {
  if (text.empty()) return false;
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(x)) return false;
  *v = x;
  return true;
}

double MetricOf(const SweepFigureRow& r, const std::string& metric) {
  const auto it = r.metrics.find(metric);
  return it == r.metrics.end() ? std::nan("") : it->second;
}

std::string ValueOf(const SweepFigureRow& r, const std::string& key) {
  const auto it = r.values.find(key);
  return it == r.values.end() ? "" : it->second;
}

bool LogScaleMetric(const std::string& metric) { return metric.rfind("error_ratio_", 0) == 0; }

std::string DrawMetric(const std::string& dir, const SweepFigureInput& in, const std::string& key,
                       const std::string& metric, const std::vector<std::string>& others) {
  std::string label;
  double scale = 1.0;
  MetricAxis(metric, &label, &scale);
  // line name (the other keys' values) -> x -> the values (one per seed)
  std::map<std::string, std::map<double, std::vector<double>>> lines;
  for (const SweepFigureRow& r : in.rows) {
    double x;
    const double y = MetricOf(r, metric);
    if (!Number(ValueOf(r, key), &x) || !std::isfinite(y)) continue;
    std::string name;
    for (const std::string& k : others) name += (name.empty() ? "" : ", ") + k + "=" + ValueOf(r, k);
    lines[name][x].push_back(scale * y);
  }
  if (lines.empty()) return "";
  io::PlotAxes axes;
  double lo = INFINITY, hi = 0;
  bool repeated = false;  // some x has several values (seeds): its band is drawn
  size_t colour = 0;
  for (const auto& [name, points] : lines) {
    io::PlotSeries s;
    s.label = name.empty() ? metric : name;
    s.color = io::palette::Cycle(colour++);
    s.width = 1.2;
    s.dots = true;
    bool band = false;
    for (const auto& [x, ys] : points) {
      double sum = 0;
      for (const double v : ys) sum += v;
      s.x.push_back(x);
      s.y.push_back(sum / static_cast<double>(ys.size()));
      s.band_low.push_back(*std::min_element(ys.begin(), ys.end()));
      s.band_high.push_back(*std::max_element(ys.begin(), ys.end()));
      band |= ys.size() > 1;
      for (const double v : ys)
        if (v > 0) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
    }
    if (!band) s.band_low.clear(), s.band_high.clear();
    repeated |= band;
    axes.series.push_back(std::move(s));
  }
  axes.log_y = LogScaleMetric(metric) || (hi > 0 && hi / lo > 30);
  axes.ylabel = label;
  axes.legend = lines.size() > 1 || !lines.begin()->first.empty();
  axes.legend_corner = io::PlotAxes::Corner::kBest;
  io::PlotFigure f;
  f.title = label + " against " + key + (repeated ? " (mean of the seeds, band: min to max)" : "");
  f.xlabel = key;
  f.width_px = 880;
  f.height_px = 500;
  f.axes.push_back(std::move(axes));
  const std::string path =
      summary::InSweep(dir, summary::SweepFile::kMetricFigure, {{"metric", SafeName(metric)}, {"key", SafeName(key)}});
  io::WriteSvgFigure(path, f);
  return path;
}

std::string DrawFig10(const std::string& dir, const SweepFigureInput& in, const std::vector<Fig10Point>& fig10) {
  if (fig10.empty()) return "";
  io::PlotAxes axes;
  axes.log_y = true;
  axes.ylabel = "E_R(k), eq (28)";
  axes.legend = true;
  axes.legend_corner = io::PlotAxes::Corner::kBest;
  struct Column {
    double Fig10Point::*value;
    io::PlotSeries::Style style;
    const char* colour;
    const char* label;
  };
  const Column columns[] = {
      {&Fig10Point::analysis_multirate, io::PlotSeries::Style::kLine, io::palette::kPipeline,
       "multirate, exact linear model"},
      {&Fig10Point::pipeline_multirate, io::PlotSeries::Style::kCircles, io::palette::kPipeline, "multirate, pipeline"},
      {&Fig10Point::analysis_single_rate, io::PlotSeries::Style::kDashed, io::palette::kLinear,
       "single rate, exact linear model"},
      {&Fig10Point::pipeline_single_rate, io::PlotSeries::Style::kCircles, io::palette::kLinear,
       "single rate, pipeline"}};
  for (const Column& c : columns) {
    io::PlotSeries s;
    for (const Fig10Point& p : fig10) {
      const double v = p.*c.value;
      if (std::isfinite(v) && v > 0) {
        s.x.push_back(p.k);
        s.y.push_back(v);
      }
    }
    if (s.x.empty()) continue;
    s.style = c.style;
    s.color = c.colour;
    s.label = c.label;
    s.width = 1.2;
    axes.series.push_back(std::move(s));
  }
  std::map<double, std::vector<double>> floor;  // k -> the floors of its points
  for (const SweepFigureRow& r : in.rows) {
    double k;
    const double f = MetricOf(r, "error_ratio_floor");
    if (Number(ValueOf(r, kOrderKey), &k) && std::isfinite(f) && f > 0) floor[k].push_back(f);
  }
  if (!floor.empty()) {
    io::PlotSeries s;
    for (const auto& [k, fs] : floor) {
      double sum = 0;
      for (const double v : fs) sum += v;
      s.x.push_back(k);
      s.y.push_back(sum / static_cast<double>(fs.size()));
    }
    s.style = io::PlotSeries::Style::kDotted;
    s.color = "grey";
    s.width = 1.2;
    s.label = "floor of the feature error (its RMS / the target's)";
    axes.series.push_back(std::move(s));
  }
  if (axes.series.empty()) return "";
  io::PlotFigure f;
  f.title = "Error ratio through the whole pipeline beside the exact linear model (paper Fig. 10)";
  f.xlabel = "k (target at k w0)";
  f.width_px = 880;
  f.height_px = 500;
  f.axes.push_back(std::move(axes));
  const std::string path = summary::InSweep(dir, summary::SweepFile::kFig10Figure);
  io::WriteSvgFigure(path, f);
  return path;
}

}  // namespace

bool MetricAxis(const std::string& metric, std::string* label, double* scale) {
  static const std::map<std::string, std::pair<std::string, double>> kAxes = {
      {"steady_rms_m", {"steady-state RMS error [mm]", 1e3}},
      {"steady_max_m", {"steady-state max error [mm]", 1e3}},
      {"settle_time_sec", {"settling time [s]", 1.0}},
      {"peak_after_switch_m", {"peak error after the switch [mm]", 1e3}},
      {"feature_error_rms_px", {"feature error RMS [px]", 1.0}},
      {"frames_invalid", {"frames without a valid feature", 1.0}},
      {"linear_steady_rms_m", {"exact linear model: steady-state RMS [mm]", 1e3}},
      {"steady_rms_vs_linear", {"steady RMS: pipeline / exact linear model", 1.0}},
      {"error_ratio_pipeline", {"E_R through the pipeline", 1.0}},
      {"error_ratio_analysis", {"E_R of the exact linear model", 1.0}},
      {"error_ratio_floor", {"E_R floor of the feature error", 1.0}},
  };
  const auto it = kAxes.find(metric);
  if (it == kAxes.end()) return false;
  *label = it->second.first;
  *scale = it->second.second;
  return true;
}

std::string SafeName(const std::string& name) {
  std::string out = name;
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return out;
}

std::vector<std::string> DrawSweepFigures(const std::string& dir, const SweepFigureInput& in,
                                          const std::vector<Fig10Point>& fig10) {
  // What an earlier collect drew (SVG now, PNG in earlier versions) goes first: no stale figure stays.
  std::vector<std::string> drawn = summary::EarlierSweepFiles();
  for (const summary::SweepFile f : {summary::SweepFile::kMetricFigure, summary::SweepFile::kFig10Figure})
    drawn.push_back(summary::FileName(f));
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (std::any_of(drawn.begin(), drawn.end(), [&](const std::string& p) { return summary::Matches(p, name); })) {
      std::error_code rm;
      fs::remove(e.path(), rm);
      if (rm) throw RunError("cannot remove " + e.path().string() + " of an earlier collect: " + rm.message());
    }
  }
  std::vector<std::string> keys;
  for (const std::string& k : in.swept_keys)
    if (k != kSeedKey) keys.push_back(k);
  // Numeric keys: every point's value a number, and more than one value.
  std::vector<std::string> numeric;
  for (const std::string& k : keys) {
    std::set<std::string> distinct;
    bool all = !in.rows.empty();
    for (const SweepFigureRow& r : in.rows) {
      double v;
      all = all && Number(ValueOf(r, k), &v);
      distinct.insert(ValueOf(r, k));
    }
    if (all && distinct.size() > 1) numeric.push_back(k);
  }
  const auto zipped = [&](const std::string& k) {
    return std::find(in.zip_keys.begin(), in.zip_keys.end(), k) != in.zip_keys.end();
  };
  std::string first_zip_numeric;
  for (const std::string& k : numeric)
    if (zipped(k) && first_zip_numeric.empty()) first_zip_numeric = k;
  std::vector<std::string> written;
  for (const std::string& key : numeric) {
    if (zipped(key) && key != first_zip_numeric) continue;
    std::vector<std::string> others;
    for (const std::string& k : keys)
      if (k != key && !(zipped(key) && zipped(k))) others.push_back(k);
    for (const std::string& metric : in.metrics) {
      std::string label;
      double scale;
      if (!MetricAxis(metric, &label, &scale)) continue;
      const std::string p = DrawMetric(dir, in, key, metric, others);
      if (!p.empty()) written.push_back(p);
    }
  }
  const std::string p = DrawFig10(dir, in, fig10);
  if (!p.empty()) written.push_back(p);
  return written;
}

}  // namespace mrvs::experiment
