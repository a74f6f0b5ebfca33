// The arm-response figures (issue: "Fidelity to eq (26), measured"): the simulated arm's frequency
// response, by correlation over whole periods from 0.1 Hz to the Nyquist frequency of Tu = 10 ms,
// against eq (26) and the sampled inner-loop model, nominal and with 20 % inertia or payload mismatch,
// with and without the disturbance observer.
#include "mrvs/arm/response.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "mrvs/arm/inner_loop_model.h"

namespace mrvs::arm {
namespace {

constexpr double kH = 1e-3;

class ArmResponse : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // 0.1 Hz .. 50 Hz (Nyquist of Tu = 10 ms), 16 points per axis.
    const std::vector<int> periods = ResponsePeriodsSteps(kH, 0.1, 50.0, 16);
    for (const ResponseCase& c : RobustnessCases(ArmParams{}))
      tables_[c.name] = MeasureResponseTable(c.params, kH, 900.0, 60.0, periods);
  }
  static MatchSummary Eq26(const std::string& name, double f_max = 10.0) {
    const MatchSummary m = Match(tables_.at(name), ModelKind::kEq26, f_max);
    std::printf("%-28s vs eq (26) up to %4.0f Hz: %.3f dB, %.2f deg, cross %.1f dB\n", name.c_str(), f_max,
                m.max_gain_error_db, m.max_phase_error_deg, m.max_cross_db);
    return m;
  }
  static std::map<std::string, std::vector<ResponseRow>> tables_;
};
std::map<std::string, std::vector<ResponseRow>> ArmResponse::tables_;

TEST_F(ArmResponse, TestFrequenciesSpanTheRange) {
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
