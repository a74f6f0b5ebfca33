#pragma once
// Frequency response of the simulated arm (nonlinear dynamics, DOB and workspace controller at the arm
// period), for checking eq (26) and the sampled inner-loop model (inner_loop_model.h).
//
// All test frequencies at once: an odd multisine. With a window of L arm steps (f0 = 1 / (L h), the
// lowest test frequency) the command on one axis is
//   x_ref[k] = x0 + a sum_i sin(2 pi m_i k / L + phi_i)   (x0 = p_WC at the initial pose; the other axis
//                                                        stays at x0)
// for odd harmonics m_i, log-spaced where that leaves them at least two apart, phases phi_i = pi i^2 / n
// (a low crest factor) and a scaled so that the command's peak is `amplitude_m`. After `settle_sec` the
// simulated p_WC[k] is correlated over one whole window with each line:
//   G(f_i) = sum (p_WC[k] - x0) e^{-j 2 pi m_i k / L} / sum (x_ref[k] - x0) e^{-j 2 pi m_i k / L}
// which for a linear loop is exactly its discrete frequency response y/r at z = e^{j 2 pi m_i / L}: DC and
// the other lines cancel over the window. The arm's quadratic terms (Coriolis, the pose-dependent inertia)
// make sums and differences of two odd lines, which are even and fall between the test lines; what lands
// on them is of third order in the command.
//
// MeasureArmResponse is the same measurement one frequency at a time (one run per frequency, each a whole
// number of arm steps per period): fifteen times the arm steps for 40 frequencies from 0.1 Hz; the
// reference the multisine is tested against.
#include <complex>
#include <cstdint>
#include <string>
#include <vector>

#include "mrvs/arm/params.h"

namespace mrvs::arm {

struct ResponseOptions {
  double amplitude_m = 1e-3;    // peak of the command about x0: small, the loop stays in its linear range
  double settle_sec = 1.0;      // the slowest nominal pole, a double pole at -30 rad/s, decays to ~3e-12
  double min_window_sec = 0.5;  // shortest correlation window (one frequency at a time)
};

/// The test signal of a multisine measurement.
struct Multisine {
  int window_steps = 0;                         // L: one period of every line
  std::vector<int> harmonics;                   // m_i, odd, increasing
  std::vector<double> phases;                   // phi_i [rad]
  double component_amplitude_m = 0.0;           // a, so that max_k |x_ref[k] - x0| = amplitude_m
  std::vector<double> command_m;                // x_ref[k] - x0 for k = 0 .. L-1 (it repeats every window)
  std::vector<std::complex<double>> basis;      // e^{-j 2 pi q / L}, q = 0 .. L-1
  std::vector<std::complex<double>> line_sums;  // sum_k command_m[k] e^{-j 2 pi m_i k / L}, per line
  double freq_hz(size_t i, double arm_period_sec) const {
    return harmonics[i] / (static_cast<double>(window_steps) * arm_period_sec);
  }
};

/// Odd harmonics from 1 to the largest odd one <= max_harmonic, `points` of them (fewer when there are
/// not that many odd numbers): ratios as equal as can be while consecutive lines stay at least two apart.
std::vector<int> ResponseHarmonics(int max_harmonic, int points);

/// The multisine for test frequencies from f_min_hz (the window is one period of it, rounded to whole arm
/// steps) to f_max_hz, which must not pass the Nyquist frequency 1/(2h).
Multisine MakeMultisine(double arm_period_sec, double f_min_hz, double f_max_hz, int points,
                        const ResponseOptions& options = {});

/// The multisine of the given odd harmonics (increasing, each below window_steps / 2) over a window of
/// window_steps arm steps.
Multisine MakeMultisine(int window_steps, std::vector<int> harmonics, const ResponseOptions& options = {});

struct MeasuredResponse {
  double freq_hz = 0.0;
  int axis = 0;
  std::complex<double> direct;  // p_WC[axis] / x_ref[axis]
  std::complex<double> cross;   // p_WC[other axis] / x_ref[axis] (coupling left over)
  int64_t steps = 0, saturated_steps = 0, near_singular_steps = 0;
};

/// Runs the arm (a fresh ArmSimulator) with the multisine on `axis`: one response per line, in order
/// (steps and the saturation counts are the run's, the same in each).
std::vector<MeasuredResponse> MeasureArmMultisine(const ArmParams& p, double arm_period_sec, int axis,
                                                  const Multisine& signal, const ResponseOptions& options = {});

/// Test periods in whole arm steps, log-spaced from 1/f_min_hz to 1/f_max_hz, rounded, distinct,
/// in order of increasing frequency. f_max_hz must not exceed the Nyquist frequency 1/(2h).
std::vector<int> ResponsePeriodsSteps(double arm_period_sec, double f_min_hz, double f_max_hz, int points);

/// Runs the arm (a fresh ArmSimulator) with a sinusoid of period_steps arm steps on `axis` (amplitude_m
/// its amplitude).
MeasuredResponse MeasureArmResponse(const ArmParams& p, double arm_period_sec, int axis, int period_steps,
                                    const ResponseOptions& options = {});

/// One row of a response table: the measured loop against eq (26) and the nominal sampled model.
struct ResponseRow {
  double freq_hz = 0.0;
  int axis = 0;
  std::complex<double> measured, eq26, sampled, cross;
  // Of the measuring run, the same in every row of an axis (0 for a small command).
  int64_t saturated_steps = 0, near_singular_steps = 0;
};

/// The rows of one axis (one run), in order of frequency.
std::vector<ResponseRow> MeasureResponseRows(const ArmParams& p, double arm_period_sec, double kp, double kd, int axis,
                                             const Multisine& signal, const ResponseOptions& options = {});

/// Measures both axes with the multisine (one run per axis, the rows of axis 0 first); eq (26) with plant gains kp, kd
/// (the visual loop's model) and the sampled model of inner_loop_model.h for the arm's own gains.
std::vector<ResponseRow> MeasureResponseTable(const ArmParams& p, double arm_period_sec, double kp, double kd,
                                              const Multisine& signal, const ResponseOptions& options = {});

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
