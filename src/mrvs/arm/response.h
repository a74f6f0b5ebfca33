#pragma once
// Frequency response of the simulated arm (nonlinear dynamics, DOB and workspace controller at the arm
// period), measured by correlation over whole periods, for checking eq (26) and the sampled inner-loop
// model (inner_loop_model.h).
//
// For a test frequency f whose period is a whole number P of arm periods h, the command on one axis is
//   x_ref[k] = x0 + amplitude sin(2 pi f k h)   (x0 = p_WC at the initial pose; the other axis stays at x0)
// and after `settle_sec` (rounded up to whole periods of f) the simulated p_WC[k] is correlated with
// exp(-j 2 pi f k h) over whole periods (at least `min_window_sec`):
//   G = sum (p_WC[k] - x0) e^{-j w k h} / sum (x_ref[k] - x0) e^{-j w k h}
// which for a linear loop is exactly its discrete frequency response y/r at z = e^{j w h} (DC and every
// other harmonic of f cancel over whole periods).
#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include "mrvs/arm/params.h"

namespace mrvs::arm {

struct ResponseOptions {
  double amplitude_m = 1e-3;    // small: the loop stays in its linear range
  double settle_sec = 1.0;      // the slowest nominal pole, a double pole at -30 rad/s, decays to ~3e-12
  double min_window_sec = 0.5;  // shortest correlation window
};

struct MeasuredResponse {
  double freq_hz = 0.0;
  int axis = 0;
  std::complex<double> direct;  // p_WC[axis] / x_ref[axis]
  std::complex<double> cross;   // p_WC[other axis] / x_ref[axis] (coupling left over)
  int64_t steps = 0, saturated_steps = 0, near_singular_steps = 0;
};

/// Test periods in whole arm steps, log-spaced from 1/f_min_hz to 1/f_max_hz, rounded, distinct,
/// in order of increasing frequency. f_max_hz must not exceed the Nyquist frequency 1/(2h).
std::vector<int> ResponsePeriodsSteps(double arm_period_sec, double f_min_hz, double f_max_hz, int points);

/// Runs the arm (a fresh ArmSimulator) with a sinusoid of period_steps arm steps on `axis`.
MeasuredResponse MeasureArmResponse(const ArmParams& p, double arm_period_sec, int axis, int period_steps,
                                    const ResponseOptions& options = {});

/// One row of a response table: the measured loop against eq (26) and the nominal sampled model.
struct ResponseRow {
  double freq_hz = 0.0;
  int axis = 0;
  std::complex<double> measured, eq26, sampled, cross;
  int64_t saturated_steps = 0, near_singular_steps = 0;  // of the measuring run (0 for a small command)
};

/// Measures both axes at every test period; eq (26) with plant gains kp, kd (the visual loop's model)
/// and the sampled model of inner_loop_model.h for the arm's own gains.
std::vector<ResponseRow> MeasureResponseTable(const ArmParams& p, double arm_period_sec, double kp, double kd,
                                              const std::vector<int>& periods_steps,
                                              const ResponseOptions& options = {});

/// Worst |gain error| [dB] and |phase error| [deg] of measured / model over rows with freq_hz <= f_max_hz.
struct MatchSummary {
  double max_gain_error_db = 0.0;
  double max_phase_error_deg = 0.0;
  double max_cross_db = -400.0;  // largest |cross| / |direct| in dB over the same rows
};
enum class ModelKind { kEq26, kSampled };
MatchSummary Match(const std::vector<ResponseRow>& rows, ModelKind model, double f_max_hz);

/// The robustness cases of arm-response, all derived from the scenario's arm `base`:
///   as_configured, inertia_minus_20pct (nominal_inertia_scale x 0.8), inertia_plus_20pct (x 1.2),
///   payload_20pct (a point payload adding 20 % to the nominal inertia of the elbow joint,
///   m l2^2 = 0.2 a3), each with the DOB as configured and again without it ("_no_dob").
struct ResponseCase {
  std::string name;
  ArmParams params;
};
std::vector<ResponseCase> RobustnessCases(const ArmParams& base);

}  // namespace mrvs::arm
