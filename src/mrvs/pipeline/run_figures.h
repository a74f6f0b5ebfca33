#pragma once
// The two figures of a pipeline run, beside its exact linear counterpart (paper Fig. 9 style), drawn as
// SVG in the launcher's process (io/svg_plot.h).
#include <string>

#include "mrvs/summary/metrics.h"
#include "mrvs/summary/run_summary.h"

namespace mrvs::pipeline {

/// Writes RUN_DIR/errors.svg (the position error over the whole run, X and Y, the pipeline's and the
/// linear model's; a dotted line at the feedforward controller's switch) and RUN_DIR/errors_steady.svg
/// (the last base period, with markers at the rejection points t = i Ty + nu_k Ty where the design's
/// error is zero), from RUN_DIR/errors.csv, `linear_errors_csv` and the run's summary (its name,
/// controller and timing). RunError naming a file that cannot be read or written.
void DrawRunFigures(const std::string& run_dir, const std::string& linear_errors_csv, const summary::RunSummary& s);
/// The same with the linear counterpart's samples at hand (pipeline::LinearCounterpart::samples).
void DrawRunFigures(const std::string& run_dir, const summary::ErrorSamples& linear, const summary::RunSummary& s);

}  // namespace mrvs::pipeline
