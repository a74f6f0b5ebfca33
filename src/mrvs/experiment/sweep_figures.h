#pragma once
// A sweep's figures, drawn as SVG by mrvs_sweep collect (io/svg_plot.h; no plotting process):
//
// - for each numeric swept key and each metric with any value, <metric>_vs_<key>.svg: the metric against
//   the key, one line per combination of the other swept keys (categorical ones such as controller.type,
//   and other numeric ones); the seeds of a repeated point as their mean with a min-max band. Zip keys go
//   together: plotted against the first numeric one of them only, never splitting lines. A logarithmic y
//   axis for the E_R metrics, and where the positive values span more than a factor 30.
// - with a Fig. 10 sweep, fig10_pipeline.svg: E_R(k) through the pipeline beside the exact linear model,
//   for both controllers, and the floor that the feature error sets (paper Fig. 10).
#include <map>
#include <string>
#include <vector>

namespace mrvs::experiment {

/// One finished point: its swept values (as written in sweep.csv) and its metrics (NaN: none).
struct SweepFigureRow {
  std::map<std::string, std::string> values;
  std::map<std::string, double> metrics;
};

struct SweepFigureInput {
  std::vector<SweepFigureRow> rows;     // the points that are done
  std::vector<std::string> swept_keys;  // in the plan's order, "seed" included
  std::vector<std::string> zip_keys;    // those of them that go together
  std::vector<std::string> metrics;     // the sweep's metric names, in sweep.csv's order
};

/// E_R(k) of one k: per controller type, the exact linear model's and the pipeline's (NaN: none).
struct Fig10Point {
  double k = 0;
  double analysis_multirate, pipeline_multirate, analysis_single_rate, pipeline_single_rate;
};

/// The axis label and the factor to its unit of a metric worth a plot; false for the others.
bool MetricAxis(const std::string& metric, std::string* label, double* scale);

/// File name part of a key or metric: letters, digits, '-' and '_' kept, anything else '_'.
std::string SafeName(const std::string& name);

/// Removes the figures an earlier collect drew in `dir` (*_vs_*.svg and .png, fig10_pipeline.svg and .png),
/// then draws this sweep's; returns the files written (paths). RunError naming a file that cannot be written.
std::vector<std::string> DrawSweepFigures(const std::string& dir, const SweepFigureInput& in,
                                          const std::vector<Fig10Point>& fig10);

}  // namespace mrvs::experiment
