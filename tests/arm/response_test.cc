// The arm-response figures (issue: "Fidelity to eq (26), measured"): the simulated arm's frequency
// response, by an odd multisine with lines from 0.1 Hz to the Nyquist frequency of Tu = 10 ms,
// against eq (26) and the sampled inner-loop model, nominal and with 20 % inertia or payload mismatch,
// with and without the disturbance observer.
#include "mrvs/arm/response.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <map>

#include "mrvs/arm/inner_loop_model.h"

namespace mrvs::arm {
namespace {

constexpr double kH = 1e-3;

class ArmResponse : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // 0.1 Hz .. 50 Hz (Nyquist of Tu = 10 ms), 40 lines per axis.
    signal_ = MakeMultisine(kH, 0.1, 50.0, 40);
    for (const ResponseCase& c : RobustnessCases(ArmParams{}))
      tables_[c.name] = MeasureResponseTable(c.params, kH, 900.0, 60.0, signal_);
  }
  static MatchSummary Eq26(const std::string& name, double f_max = 10.0) {
    const MatchSummary m = Match(tables_.at(name), ModelKind::kEq26, f_max);
    std::printf("%-28s vs eq (26) up to %4.0f Hz: %.3f dB, %.2f deg, cross %.1f dB\n", name.c_str(), f_max,
                m.max_gain_error_db, m.max_phase_error_deg, m.max_cross_db);
    return m;
  }
  static Multisine signal_;
  static std::map<std::string, std::vector<ResponseRow>> tables_;
};
Multisine ArmResponse::signal_;
std::map<std::string, std::vector<ResponseRow>> ArmResponse::tables_;

TEST(ResponseHarmonics, OddQuasiLogarithmicAndAtLeastTwoApart) {
  const std::vector<int> m = ResponseHarmonics(500, 40);
  ASSERT_EQ(m.size(), 40u);
  EXPECT_EQ(m.front(), 1);
  EXPECT_EQ(m.back(), 499);  // the largest odd harmonic
  double max_ratio = 0.0, min_ratio = 1e9;
  for (size_t i = 0; i < m.size(); ++i) {
    EXPECT_EQ(m[i] % 2, 1) << i;
    if (i == 0) continue;
    EXPECT_GE(m[i] - m[i - 1], 2) << i;
    const double r = static_cast<double>(m[i]) / m[i - 1];
    // Where two apart is not the binding constraint (above 2 / (r - 1)), the ratios are equal up to the
    // rounding to odd numbers: +-2 on each line.
    if (m[i - 1] > 40 && i + 1 < m.size()) {
      max_ratio = std::max(max_ratio, r);
      min_ratio = std::min(min_ratio, r);
    }
  }
  EXPECT_LT(max_ratio / min_ratio, (1.0 + 2.0 / 40) * (1.0 + 2.0 / 40));
  // Fewer odd numbers than points: all of them.
  EXPECT_EQ(ResponseHarmonics(9, 40), (std::vector<int>{1, 3, 5, 7, 9}));
  EXPECT_EQ(ResponseHarmonics(10, 40), (std::vector<int>{1, 3, 5, 7, 9}));
  EXPECT_EQ(ResponseHarmonics(101, 2), (std::vector<int>{1, 101}));
}

TEST(Multisine, PeakIsTheAmplitudeAndEachLineIsItsComponent) {
  const Multisine s = MakeMultisine(kH, 0.1, 50.0, 40);
  ASSERT_EQ(s.window_steps, 10000);
  ASSERT_EQ(s.harmonics.size(), 40u);
  EXPECT_DOUBLE_EQ(s.freq_hz(0, kH), 0.1);
  EXPECT_NEAR(s.freq_hz(39, kH), 49.9, 1e-12);
  double peak = 0.0;
  for (double x : s.command_m) peak = std::max(peak, std::fabs(x));
  EXPECT_NEAR(peak, 1e-3, 1e-15);
  // The command recomputed from its definition with std::sin, and each line's Fourier coefficient over
  // the window: a / 2 at every excited line, nothing at the even lines between them.
  for (int k : {0, 1, 1234, 9999}) {
    double x = 0.0;
    for (size_t i = 0; i < s.harmonics.size(); ++i)
      x += s.component_amplitude_m * std::sin(2.0 * M_PI * s.harmonics[i] * k / s.window_steps + s.phases[i]);
    EXPECT_NEAR(s.command_m[k], x, 1e-15) << k;
  }
  for (int m : {1, 2, 61, 62, 499}) {
    std::complex<double> c = 0.0;
    for (int k = 0; k < s.window_steps; ++k)
      c += s.command_m[k] * std::polar(1.0, -2.0 * M_PI * m * k / s.window_steps);
    c /= s.window_steps;
    const bool excited = std::find(s.harmonics.begin(), s.harmonics.end(), m) != s.harmonics.end();
    EXPECT_NEAR(std::abs(c), excited ? s.component_amplitude_m / 2 : 0.0, 1e-15) << m;
  }
}

// The multisine against the same arm measured one frequency at a time: the lines do not disturb each
// other beyond the arm's third-order terms. At 0.1, 0.5 and 2.5 Hz (whole arm steps per period) with
// MeasureArmResponse, and at every fifth line with a multisine of that line alone (1 mm, the same window).
TEST_F(ArmResponse, MultisineEqualsOneFrequencyAtATime) {
  const std::vector<ResponseCase> cases = RobustnessCases(ArmParams{});
  for (const char* name : {"as_configured", "payload_20pct", "inertia_minus_20pct_no_dob"}) {
    const ArmParams& p =
        std::find_if(cases.begin(), cases.end(), [&](const ResponseCase& c) { return c.name == name; })->params;
    const std::vector<ResponseRow>& rows = tables_.at(name);
    const size_t n = signal_.harmonics.size();
    int compared = 0;
    for (size_t i = 0; i < n; ++i) {
      const int m = signal_.harmonics[i];
      const bool whole_period = signal_.window_steps % m == 0;
      if (!whole_period && i % 5 != 4) continue;
      for (int axis = 0; axis < 2; ++axis) {
        const ResponseRow& row = rows[axis * n + i];
        ASSERT_EQ(row.axis, axis);
        std::complex<double> direct, cross;
        if (whole_period) {
          const MeasuredResponse one = MeasureArmResponse(p, kH, axis, signal_.window_steps / m);
          direct = one.direct;
          cross = one.cross;
        } else {
          const MeasuredResponse one = MeasureArmMultisine(p, kH, axis, MakeMultisine(signal_.window_steps, {m}))[0];
          direct = one.direct;
          cross = one.cross;
        }
        // 1e-5 relative: 1e-4 dB and 6e-4 deg, ten times under the sampled-model bound below; the cross
        // term relative to the direct one.
        EXPECT_LT(std::abs(row.measured / direct - 1.0), 1e-5) << name << " line " << m << " axis " << axis;
        EXPECT_LT(std::abs(row.cross - cross), 1e-5 * std::abs(direct)) << name << " line " << m << " axis " << axis;
        ++compared;
      }
    }
    EXPECT_EQ(compared, 2 * (3 + 8)) << name;
  }
}

TEST(ResponsePeriodsSteps, SpanTheRange) {
  const std::vector<int> periods = ResponsePeriodsSteps(kH, 0.1, 50.0, 16);
  ASSERT_EQ(periods.size(), 16u);
  EXPECT_EQ(periods.front(), 10000);  // 0.1 Hz
  EXPECT_EQ(periods.back(), 20);      // 50 Hz
  for (size_t i = 1; i < periods.size(); ++i) EXPECT_LT(periods[i], periods[i - 1]);
}

TEST_F(ArmResponse, NominalArmMatchesEq26AndTheSampledModel) {
  const MatchSummary m = Eq26("as_configured");
  // The bound.
  EXPECT_LT(m.max_gain_error_db, 0.5);
  EXPECT_LT(m.max_phase_error_deg, 5.0);
  // The sampled model is exact up to the arm's nonlinearity at 1 mm (quadratic, ~1e-6 relative):
  // 1e-3 dB and 0.01 deg, all the way to 50 Hz.
  const MatchSummary s = Match(tables_.at("as_configured"), ModelKind::kSampled, 50.0);
  std::printf("as_configured vs sampled model up to 50 Hz: %.2e dB, %.2e deg\n", s.max_gain_error_db,
              s.max_phase_error_deg);
  EXPECT_LT(s.max_gain_error_db, 1e-3);
  EXPECT_LT(s.max_phase_error_deg, 1e-2);
  // Decoupled: a command on one axis moves the other by less than -60 dB of its own response.
  EXPECT_LT(m.max_cross_db, -60.0);
  // Eq (26) is measurably off near the Nyquist frequency of Tu, where the 1 ms hold's phase is 9 deg:
  // the sampled model is what the visual loop should design on there (plant.model: sampled_inner_loop).
  EXPECT_GT(Eq26("as_configured", 50.0).max_phase_error_deg, 2.0);
}

TEST_F(ArmResponse, ObserverKeepsTheMatchUnderTwentyPercentMismatch) {
  for (const char* name : {"inertia_minus_20pct", "inertia_plus_20pct", "payload_20pct"}) {
    const MatchSummary with = Eq26(name);
    const MatchSummary without = Eq26(std::string(name) + "_no_dob");
    EXPECT_LT(with.max_gain_error_db, 0.5) << name;
    EXPECT_LT(with.max_phase_error_deg, 5.0) << name;
    // Without the observer the same arm misses the bound: the nominal model's error goes straight into
    // the loop gain (q'' = M^-1 M_n q''_ref), at every frequency. At least twice the error in phase.
    EXPECT_TRUE(without.max_gain_error_db > 0.5 || without.max_phase_error_deg > 5.0) << name;
    EXPECT_GT(without.max_phase_error_deg, 2.0 * with.max_phase_error_deg) << name;
  }
}

}  // namespace
}  // namespace mrvs::arm
