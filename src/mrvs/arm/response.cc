#include "mrvs/arm/response.h"

#include <algorithm>
#include <cmath>

#include "mrvs/arm/inner_loop_model.h"
#include "mrvs/arm/kinematics.h"
#include "mrvs/arm/model.h"
#include "mrvs/arm/simulator.h"
#include "mrvs/common/error.h"
#include "mrvs/common/periods.h"

namespace mrvs::arm {

namespace {

// The quasi-logarithmic odd grid of ratio r: each line the nearest odd number to r times the last, at
// least two above it, up to max_odd (always the last).
std::vector<int> OddGrid(double r, int max_odd) {
  std::vector<int> g = {1};
  while (g.back() < max_odd) {
    const double c = g.back() * r;
    const int m = std::max(g.back() + 2, 2 * static_cast<int>(std::lround((c - 1.0) / 2.0)) + 1);
    g.push_back(std::min(m, max_odd));
  }
  return g;
}

}  // namespace

std::vector<int> ResponseHarmonics(int max_harmonic, int points) {
  MRVS_CHECK(max_harmonic >= 1 && points >= 2, "bad harmonic range");
  const int max_odd = max_harmonic % 2 == 1 ? max_harmonic : max_harmonic - 1;
  if ((max_odd + 1) / 2 <= points) return OddGrid(1.0, max_odd);
  // The number of lines falls as r grows (each line is monotone in r and in the one before):
  // the smallest r that gives at most `points`.
  double lo = 1.0, hi = static_cast<double>(max_odd);
  for (int it = 0; it < 100 && hi - lo > 1e-12 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (static_cast<int>(OddGrid(mid, max_odd).size()) > points ? lo : hi) = mid;
  }
  return OddGrid(hi, max_odd);
}

Multisine MakeMultisine(double h, double f_min_hz, double f_max_hz, int points, const ResponseOptions& o) {
  MRVS_CHECK(h > 0 && f_min_hz > 0 && f_max_hz >= f_min_hz && points >= 2, "bad frequency range");
  MRVS_CHECK(f_max_hz * 2.0 * h <= 1.0 + 1e-9, "the highest test frequency must not pass the Nyquist frequency");
  Multisine m;  // the window only
  m.window_steps = static_cast<int>(std::lround(1.0 / (f_min_hz * h)));
  MRVS_CHECK(m.window_steps >= 2, "the lowest test frequency needs at least two arm steps per period");
  const double f0 = 1.0 / (m.window_steps * h);
  return MakeMultisine(m.window_steps,
                       ResponseHarmonics(std::max(1, static_cast<int>(std::floor(f_max_hz / f0 + 1e-9))), points), o);
}

Multisine MakeMultisine(int window_steps, std::vector<int> harmonics, const ResponseOptions& o) {
  MRVS_CHECK(window_steps >= 2 && !harmonics.empty(), "a multisine needs a window and at least one line");
  for (size_t i = 0; i < harmonics.size(); ++i)
    MRVS_CHECK(harmonics[i] % 2 == 1 && 2 * harmonics[i] < window_steps && (i == 0 || harmonics[i] > harmonics[i - 1]),
               "multisine lines must be odd, increasing and below half the window");
  Multisine m;
  m.window_steps = window_steps;
  m.harmonics = std::move(harmonics);
  const int L = m.window_steps;
  const size_t n = m.harmonics.size();
  m.basis.resize(L);
  for (int q = 0; q < L; ++q) m.basis[q] = std::polar(1.0, -2.0 * M_PI * q / L);
  m.command_m.assign(L, 0.0);
  for (size_t i = 0; i < n; ++i) {
    m.phases.push_back(M_PI * static_cast<double>(i * i) / static_cast<double>(n));
    const double c = std::cos(m.phases[i]), s = std::sin(m.phases[i]);
    const int64_t step = m.harmonics[i];  // < L
    int64_t q = 0;                        // m_i k mod L: the argument exactly
    for (int k = 0; k < L; ++k, q = q + step >= L ? q + step - L : q + step) {
      // sin(w k + phi) = sin(w k) cos(phi) + cos(w k) sin(phi), with e^{-j w k} = basis[q].
      m.command_m[k] += -m.basis[q].imag() * c + m.basis[q].real() * s;
    }
  }
  double peak = 0.0;
  for (double x : m.command_m) peak = std::max(peak, std::fabs(x));
  m.component_amplitude_m = o.amplitude_m / peak;
  for (double& x : m.command_m) x *= m.component_amplitude_m;
  m.line_sums.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const int64_t step = m.harmonics[i];
    int64_t q = 0;
    for (int k = 0; k < L; ++k, q = q + step >= L ? q + step - L : q + step)
      m.line_sums[i] += m.command_m[k] * m.basis[q];
  }
  return m;
}

std::vector<MeasuredResponse> MeasureArmMultisine(const ArmParams& p, double h, int axis, const Multisine& signal,
                                                  const ResponseOptions& o) {
  MRVS_CHECK(axis == 0 || axis == 1, "axis must be 0 or 1");
  const int L = signal.window_steps;
  const size_t n = signal.harmonics.size();
  MRVS_CHECK(L >= 2 && n >= 1 && signal.phases.size() == n, "bad multisine");
  MRVS_CHECK(signal.command_m.size() == static_cast<size_t>(L) && signal.basis.size() == static_cast<size_t>(L) &&
                 signal.line_sums.size() == n,
             "bad multisine");
  const std::vector<double>& command = signal.command_m;
  ArmSimulator sim(p, h);
  const Eigen::Vector2d x0 = sim.state().p_WC_m;
  const int64_t settle = static_cast<int64_t>(std::ceil(o.settle_sec / h - 1e-9));
  std::vector<double> direct(L), cross(L);  // the window's samples, at k mod L
  Eigen::Vector2d x_ref = x0;
  for (int64_t k = 0; k < settle + L; ++k) {
    const int q = static_cast<int>(k % L);
    if (k >= settle) {
      // The sample at k h is the state before this step's command takes effect.
      const Eigen::Vector2d y = sim.state().p_WC_m - x0;
      direct[q] = y(axis);
      cross[q] = y(1 - axis);
    }
    x_ref(axis) = x0(axis) + command[q];
    sim.Step(x_ref);
  }
  std::vector<MeasuredResponse> out(n);
  for (size_t i = 0; i < n; ++i) {
    const int64_t m = signal.harmonics[i];
    const std::complex<double> sum_r = signal.line_sums[i];
    std::complex<double> sum_direct = 0.0, sum_cross = 0.0;
    int64_t q = 0;  // m k mod L (m < L)
    for (int k = 0; k < L; ++k, q = q + m >= L ? q + m - L : q + m) {
      const std::complex<double> e = signal.basis[q];
      sum_direct += direct[k] * e;
      sum_cross += cross[k] * e;
    }
    MeasuredResponse& r = out[i];
    r.freq_hz = signal.freq_hz(i, h);
    r.axis = axis;
    r.direct = sum_direct / sum_r;
    r.cross = sum_cross / sum_r;
    r.steps = sim.steps();
    r.saturated_steps = sim.saturated_steps();
    r.near_singular_steps = sim.near_singular_steps();
  }
  return out;
}

std::vector<int> ResponsePeriodsSteps(double h, double f_min_hz, double f_max_hz, int points) {
  MRVS_CHECK(h > 0 && f_min_hz > 0 && f_max_hz >= f_min_hz && points >= 2, "bad frequency range");
  MRVS_CHECK(f_max_hz * 2.0 * h <= 1.0 + 1e-9, "the highest test frequency must not pass the Nyquist frequency");
  const double p_long = 1.0 / (f_min_hz * h), p_short = 1.0 / (f_max_hz * h);
  std::vector<int> periods;
  for (int i = points - 1; i >= 0; --i) {
    const double p = p_short * std::pow(p_long / p_short, static_cast<double>(i) / (points - 1));
    const int n = std::max(2, static_cast<int>(std::lround(p)));
    if (periods.empty() || n != periods.back()) periods.push_back(n);
  }
  return periods;
}

MeasuredResponse MeasureArmResponse(const ArmParams& p, double h, int axis, int period_steps,
                                    const ResponseOptions& o) {
  MRVS_CHECK(axis == 0 || axis == 1, "axis must be 0 or 1");
  MRVS_CHECK(period_steps >= 2, "a test period needs at least two arm steps");
  ArmSimulator sim(p, h);
  const Eigen::Vector2d x0 = sim.state().p_WC_m;
  const int64_t P = period_steps;
  const int64_t settle = P * static_cast<int64_t>(PeriodsCovering(o.settle_sec, P * h));
  const int64_t window = P * std::max<int64_t>(1, PeriodsCovering(o.min_window_sec, P * h));
  const double w = 2.0 * M_PI / static_cast<double>(P);  // radians per arm step
  std::complex<double> sum_r = 0.0, sum_direct = 0.0, sum_cross = 0.0;
  Eigen::Vector2d x_ref = x0;
  for (int64_t k = 0; k < settle + window; ++k) {
    // Phase from k mod P keeps the argument small and the sequence exactly periodic.
    const double phase = w * static_cast<double>(k % P);
    const double r = o.amplitude_m * std::sin(phase);
    if (k >= settle) {
      // The sample at k h is the state before this step's command takes effect.
      const std::complex<double> e = std::polar(1.0, -phase);
      const Eigen::Vector2d y = sim.state().p_WC_m - x0;
      sum_direct += y(axis) * e;
      sum_cross += y(1 - axis) * e;
      sum_r += r * e;
    }
    x_ref(axis) = x0(axis) + r;
    sim.Step(x_ref);
  }
  MeasuredResponse m;
  m.freq_hz = 1.0 / (static_cast<double>(P) * h);
  m.axis = axis;
  m.direct = sum_direct / sum_r;
  m.cross = sum_cross / sum_r;
  m.steps = sim.steps();
  m.saturated_steps = sim.saturated_steps();
  m.near_singular_steps = sim.near_singular_steps();
  return m;
}

std::vector<ResponseRow> MeasureResponseRows(const ArmParams& p, double h, double kp, double kd, int axis,
                                             const Multisine& signal, const ResponseOptions& o) {
  std::vector<ResponseRow> rows;
  const AxisModel model = SampledInnerLoopAxisModel(p, h, axis);
  for (const MeasuredResponse& m : MeasureArmMultisine(p, h, axis, signal, o)) {
    rows.push_back({m.freq_hz, axis, m.direct, ContinuousPlantResponse(kp, kd, m.freq_hz),
                    FrequencyResponse(model, m.freq_hz), m.cross, m.saturated_steps, m.near_singular_steps});
  }
  return rows;
}

std::vector<ResponseRow> MeasureResponseTable(const ArmParams& p, double h, double kp, double kd,
                                              const Multisine& signal, const ResponseOptions& o) {
  std::vector<ResponseRow> rows = MeasureResponseRows(p, h, kp, kd, 0, signal, o);
  for (const ResponseRow& r : MeasureResponseRows(p, h, kp, kd, 1, signal, o)) rows.push_back(r);
  return rows;
}

MatchSummary Match(const std::vector<ResponseRow>& rows, ModelKind model, double f_max_hz) {
  MatchSummary s;
  for (const ResponseRow& r : rows) {
    if (r.freq_hz > f_max_hz * (1 + 1e-12)) continue;
    const std::complex<double> ratio = r.measured / (model == ModelKind::kEq26 ? r.eq26 : r.sampled);
    s.max_gain_error_db = std::max(s.max_gain_error_db, std::fabs(20.0 * std::log10(std::abs(ratio))));
    s.max_phase_error_deg = std::max(s.max_phase_error_deg, std::fabs(std::arg(ratio) * 180.0 / M_PI));
    s.max_cross_db = std::max(s.max_cross_db, 20.0 * std::log10(std::abs(r.cross) / std::abs(r.measured) + 1e-20));
  }
  return s;
}

std::vector<ResponseCase> RobustnessCases(const ArmParams& base) {
  std::vector<ResponseCase> cases;
  auto add = [&](const std::string& name, ArmParams p) {
    cases.push_back({name, p});
    p.dob_enabled = false;
    cases.push_back({name + "_no_dob", p});
  };
  add("as_configured", base);
  ArmParams lo = base, hi = base, payload = base;
  lo.nominal_inertia_scale *= 0.8;
  hi.nominal_inertia_scale *= 1.2;
  add("inertia_minus_20pct", lo);
  add("inertia_plus_20pct", hi);
  ArmParams bare = base;
  bare.payload_kg = 0.0;
  const double l2 = base.link_lengths_m[1];
  payload.payload_kg += 0.2 * ArmModel::True(bare).a3() / (l2 * l2);
  add("payload_20pct", payload);
  return cases;
}

}  // namespace mrvs::arm
