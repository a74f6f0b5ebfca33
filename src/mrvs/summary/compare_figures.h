#pragma once
// The overlays of several runs of the same timing (mrvs_compare), as the paper's Fig. 9 overlays
// feedforward with feedback (9a) and multirate with single rate (9b), drawn as SVG (io/svg_plot.h):
//   compare_errors.svg  e_x and e_y of every run over the whole run, each run's switch as a dotted line
//   compare_steady.svg  the same over the last base period (the longest T0 of the runs) before the common
//                       end, with each run's rejection points t = i Ty + nu_k Ty marked
#include <string>
#include <vector>

#include "mrvs/summary/metrics.h"
#include "mrvs/summary/run_summary.h"

namespace mrvs::summary {

struct ComparedRun {
  std::string label;
  RunSummary summary;
  ErrorSamples errors;  // its errors.csv
};

/// Writes both figures into `out_dir`; `name` titles them. RunError naming a file that cannot be written,
/// or a run without samples.
void DrawCompareFigures(const std::string& out_dir, const std::vector<ComparedRun>& runs, const std::string& name);

/// t = i Ty + nu_k Ty inside [from, to] (nu empty: every Ty), in order: where the design's error is zero.
std::vector<double> RejectionPoints(const SummaryTiming& timing, double from, double to);

}  // namespace mrvs::summary
