#pragma once
// The exact linear counterpart of a pipeline run of the same scenario. Per workspace axis, the plant (26)
// starts at rest at the camera's initial position (forward kinematics of arm.initial_joint_rad), the
// target's true motion p_WO(t) is the disturbance, the scenario's controller gets y[i] = e(i Ty) (no
// images; frames listed in faults are missing, as in the pipeline), and the plant is solved exactly between
// input changes. mrvs_analyze simulate runs it alone; mrvs_run runs it after a run, in the launcher's process,
// with the run's design.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "mrvs/control/design.h"
#include "mrvs/io/json.h"
#include "mrvs/scenario/scenario.h"
#include "mrvs/summary/metrics.h"
#include "mrvs/summary/run_summary.h"

namespace mrvs::pipeline {

/// What the counterpart gives.
struct LinearCounterpart {
  /// Its samples at the arm period (t_sec, e_x, e_y of errors.csv), and their figures, computed as for a
  /// pipeline run.
  summary::ErrorSamples samples;
  summary::ErrorMetrics sampled;
  // Exact, from the plant's solution: the steady state over [t_end - T0, t_end].
  std::array<double, 2> steady_window_sec = {0, 0};
  double steady_rms_m = 0, steady_rms_x_m = 0, steady_rms_y_m = 0;
  double steady_max_at_rejection_points_m = 0;  // max |e| at the design's rejection points (i + nu) Ty
  std::optional<double> switch_instant_sec;     // the feedforward controller's switch
  std::array<double, 2> initial_p_WC_m = {0, 0};
  std::vector<int> missing_frames;  // the frames the scenario drops

  /// Its summary.json (with the scenario's name, hash and timing; no provenance).
  summary::LinearSummary Summary(const scenario::Scenario& s, const control::ControllerDesign& design) const;
};

/// Simulates the counterpart and writes DIR/errors.csv (t_sec, p_WO_x, p_WO_y, p_WC_x, p_WC_y, e_x, e_y at
/// the arm period, e = p_WO - p_WC). RunError if DIR/errors.csv cannot be written.
LinearCounterpart SimulateLinearCounterpart(const scenario::Scenario& s, const control::ControllerDesign& design,
                                            const std::string& dir);

}  // namespace mrvs::pipeline
