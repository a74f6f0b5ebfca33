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

std::vector<ResponseRow> MeasureResponseTable(const ArmParams& p, double h, double kp, double kd,
                                              const std::vector<int>& periods, const ResponseOptions& o) {
  std::vector<ResponseRow> rows;
  for (int axis = 0; axis < 2; ++axis) {
    const AxisModel model = SampledInnerLoopAxisModel(p, h, axis);
    for (int period : periods) {
      const MeasuredResponse m = MeasureArmResponse(p, h, axis, period, o);
      rows.push_back({m.freq_hz, axis, m.direct, ContinuousPlantResponse(kp, kd, m.freq_hz),
                      FrequencyResponse(model, m.freq_hz), m.cross, m.saturated_steps, m.near_singular_steps});
    }
  }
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
