#pragma once
// Error figures of a run, computed the same way for a pipeline run and for its exact linear counterpart
// (mrvs_analyze simulate), from the error samples at the arm period.
#include <string>
#include <vector>

namespace mrvs::summary {

struct ErrorSamples {
  std::vector<double> t_sec, e_x, e_y;
};

struct ErrorMetrics {
  // Steady state: the last base period T0 of the run, [t_end - T0, t_end].
  double steady_rms_m = 0;  // sqrt(mean(e_x^2 + e_y^2))
  double steady_rms_x_m = 0;
  double steady_rms_y_m = 0;
  double steady_max_m = 0;  // max |e|
  // Transient.
  double initial_error_m = 0;  // |e(0)|
  double peak_error_m = 0;     // max |e| over the run
  double settle_band_m = 0;    // max(2 steady_max, 1 mm)
  double settle_time_sec = 0;  // last time |e| exceeds the band (0 if never; NaN when the band, set by a
                               // steady state above 1 mm, holds the peak too: the error never came down)
  // Feedforward switch (only when switch_time >= 0).
  double switch_instant_sec = -1;      // the first sampling instant at or after t0
  double error_at_switch_m = 0;        // max |e| over the base period before the switch instant
  double peak_after_switch_m = 0;      // max |e| after the switch instant
  double settle_after_switch_sec = 0;  // settle_time_sec - switch_instant (>= 0; NaN with settle_time_sec)
};

/// The figures of a run's error samples over its last base period and around the feedforward switch at
/// `switch_instant_sec` (control::RunTiming's, on the frame grid); < 0: no switch figures.
ErrorMetrics ComputeErrorMetrics(const ErrorSamples& e, double base_period_sec, double switch_instant_sec);

/// Reads t_sec, e_x, e_y from an errors.csv (pipeline or mrvs_analyze simulate). RunError if unreadable.
ErrorSamples ReadErrorSamples(const std::string& errors_csv);

/// v at `at` by linear interpolation of (t, v), t increasing; clamped to the first and last value outside
/// [t.front(), t.back()] (as numpy.interp); NaN when t is empty.
double InterpolateAt(const std::vector<double>& t, const std::vector<double>& v, double at);

/// Median of a list (0 for an empty one).
double Median(std::vector<double> v);

}  // namespace mrvs::summary
