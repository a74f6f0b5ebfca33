#include "mrvs/experiment/sweep_collect.h"

#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <utility>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/control/params.h"
#include "mrvs/experiment/sweep_figures.h"
#include "mrvs/io/csv.h"
#include "mrvs/scenario/loader.h"
#include "mrvs/summary/run_folder.h"
#include "mrvs/summary/run_summary.h"
#include "mrvs/summary/sweep_folder.h"

namespace mrvs::experiment {

namespace {

using summary::SweepFile;

std::string Cell(double v) { return std::isfinite(v) ? FormatDouble(v) : ""; }

// A metric of a row; NaN where it has none.
double MetricOf(const PointResult& r, const std::string& name) {
  for (const auto& [k, v] : r.metrics)
    if (k == name) return v;
  return std::nan("");
}

// Point i's row: done (its metrics from its summary) when PointIsDone, else as its point.json says. The
// figures get the rows of the points that are done.
PointResult CollectRow(const SweepSpec& spec, const SweepPlan& plan, const std::string& dir, size_t i,
                       const std::vector<std::string>& metrics, SweepFigureInput* figures) {
  const PlannedPoint& pp = plan.points[i];
  const std::string pdir = summary::PointDir(dir, pp.name);
  const std::string why_not = WhyNotDone(plan, dir, i);
  const bool ok = why_not.empty();
  const std::optional<PointStatus> st = ReadPointStatus(pdir);
  PointResult r;
  r.name = pp.name;
  r.index = static_cast<int>(i);
  r.status = ok ? PointState::kDone : st ? st->status : PointState::kPending;
  if (!ok && st) r.error = st->error;
  if (r.status == PointState::kDone && !ok) {  // its run said done; its folder does not hold it
    r.status = PointState::kFailed;
    r.error = why_not;
  }
  for (const auto& k : plan.swept_keys) r.values.emplace_back(k, ValueOf(pp.values, k));
  if (!ok) return r;
  SweepPoint p;
  p.index = static_cast<int>(i);
  p.name = pp.name;
  p.dir = pdir;
  try {
    p.scenario = scenario::LoadScenario(summary::InPoint(pdir, summary::PointFile::kScenario));
    const auto m = CollectPoint(spec, p, summary::RunSummary::Read(summary::InRun(pdir, summary::RunFile::kSummary)));
    std::map<std::string, double> byname(m.values.begin(), m.values.end());
    SweepFigureRow fr;
    for (const auto& [k, v] : r.values) fr.values[k] = v;
    fr.metrics = byname;
    figures->rows.push_back(std::move(fr));
    for (const auto& name : metrics) r.metrics.emplace_back(name, byname.count(name) ? byname[name] : std::nan(""));
  } catch (const std::exception& e) {
    r.error = std::string("cannot collect: ") + e.what();
  }
  return r;
}

// A row of sweep.csv: point, status, the swept keys, the metrics (empty where the row has none), error.
std::vector<std::string> Cells(const PointResult& r, const std::vector<std::string>& metrics) {
  std::vector<std::string> cells = {r.name, PointStateName(r.status)};
  for (const auto& [k, v] : r.values) cells.push_back(v);
  for (const auto& name : metrics) {
    size_t j = 0;
    while (j < r.metrics.size() && r.metrics[j].first != name) ++j;
    cells.push_back(j < r.metrics.size() ? Cell(r.metrics[j].second) : "");
  }
  cells.push_back(r.error);
  return cells;
}

// DIR/fig10_pipeline.csv from the done points' rows: E_R(k) of the pipeline beside the exact linear model,
// per controller type; the same points, for the figure.
std::vector<Fig10Point> WriteFig10(const std::string& dir, const std::vector<PointResult>& rows) {
  std::map<int, std::map<std::string, std::pair<double, double>>> by_k;  // k -> type -> (analysis, pipeline)
  for (const PointResult& r : rows) {
    if (r.status != PointState::kDone) continue;
    const int k = std::atoi(ValueOf(r.values, kOrderKey).c_str());
    by_k[k][ValueOf(r.values, kControllerTypeKey)] = {MetricOf(r, "error_ratio_analysis"),
                                                      MetricOf(r, "error_ratio_pipeline")};
  }
  std::vector<Fig10Point> points;
  io::CsvWriter f(summary::InSweep(dir, SweepFile::kFig10Table),
                  {"k", "analysis_multirate", "pipeline_multirate", "analysis_single_rate", "pipeline_single_rate"});
  for (const auto& [k, by_type] : by_k) {
    const auto& types = by_type;  // a lambda captures no structured binding (C++17)
    auto get = [&types](control::ControllerType t) {
      auto it = types.find(control::ControllerTypeName(t));
      return it == types.end() ? std::make_pair(std::nan(""), std::nan("")) : it->second;
    };
    const auto mr = get(control::ControllerType::kMultirateFeedbackRepetitive),
               sr = get(control::ControllerType::kSingleRate);
    f.Row({static_cast<double>(k), mr.first, mr.second, sr.first, sr.second});
    points.push_back({static_cast<double>(k), mr.first, mr.second, sr.first, sr.second});
  }
  f.Close();
  return points;
}

}  // namespace

CollectReport CollectSweep(const std::string& dir, SweepPlan plan) {
  SweepSpec spec;
  spec.file = plan.sweep_file;
  spec.analysis = plan.analysis;
  const std::vector<std::string>& keys = plan.swept_keys;
  // This version's metrics, also for a folder planned before.
  const std::vector<std::string> metrics = MetricNames(spec);
  std::vector<std::string> columns = {"point", "status"};
  columns.insert(columns.end(), keys.begin(), keys.end());
  columns.insert(columns.end(), metrics.begin(), metrics.end());
  columns.push_back("error");
  io::CsvWriter csv(summary::InSweep(dir, SweepFile::kTable), columns);
  CollectReport report;
  SweepResults results;
  SweepFigureInput figures;  // the finished points, for the figures
  figures.swept_keys = keys;
  figures.metrics = metrics;
  figures.zip_keys = plan.zip_keys;
  for (size_t i = 0; i < plan.points.size(); ++i) {
    PointResult r = CollectRow(spec, plan, dir, i, metrics, &figures);
    if (r.status == PointState::kDone) {
      ++report.done;
    } else if (r.status == PointState::kPending) {
      ++report.pending;
    } else {
      ++report.failed;
      report.failures.push_back(r.name + ": " + (r.error.empty() ? PointStateName(r.status) : r.error));
    }
    csv.TextRow(Cells(r, metrics));
    results.results.push_back(std::move(r));
  }
  csv.Close();
  // fig10: E_R(k) through the pipeline beside the exact linear model, per controller type.
  report.fig10 = HasAnalysis(spec, kFig10Analysis);
  const std::vector<Fig10Point> fig10_points =
      report.fig10 ? WriteFig10(dir, results.results) : std::vector<Fig10Point>{};
  results.done = report.done;
  results.failed = report.failed;
  results.pending = report.pending;
  plan.metrics = metrics;
  plan.collected = std::move(results);
  plan.Write(summary::InSweep(dir, SweepFile::kPlan));
  try {  // the figures, drawn here (milliseconds: no plotting process)
    DrawSweepFigures(dir, figures, fig10_points);
  } catch (const RunError& e) {
    report.plot_error = e.what();
  }
  return report;
}

}  // namespace mrvs::experiment
