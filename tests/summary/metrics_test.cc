// ComputeErrorMetrics on error samples whose figures follow in closed form.
#include "mrvs/summary/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace mrvs::summary {
namespace {

// e_x = f(t), e_y = 0 at 1 ms over [0, 10] s.
ErrorSamples Samples(const std::function<double(double)>& f) {
  ErrorSamples e;
  for (int i = 0; i <= 10000; ++i) {
    const double t = i * 1e-3;
    e.t_sec.push_back(t);
    e.e_x.push_back(f(t));
    e.e_y.push_back(0.0);
  }
  return e;
}

TEST(ErrorMetrics, AnErrorThatDecaysSettlesWhereItLastLeavesTheBand) {
  // 80 mm decaying with 0.2 s: the steady window (the last T0 = 1 s) is far below the 1 mm floor, so the band
  // is 1 mm, left for the last time at t = 0.2 ln(80) = 0.876 s.
  const ErrorMetrics m = ComputeErrorMetrics(Samples([](double t) { return 0.08 * std::exp(-t / 0.2); }), 1.0, -1);
  EXPECT_DOUBLE_EQ(m.initial_error_m, 0.08);
  EXPECT_DOUBLE_EQ(m.peak_error_m, 0.08);
  EXPECT_EQ(m.settle_band_m, 1e-3);
  EXPECT_NEAR(m.settle_time_sec, 0.2 * std::log(80.0), 1e-3);  // the 1 ms sampling
  EXPECT_NEAR(m.steady_max_m, 0.08 * std::exp(-9.0 / 0.2), 1e-20);
}

// A run that never tracks: its steady state as large as its peak. The band its steady state sets holds
// the peak, so the error never came down: no settling time (not 0, which reads as "at once").
TEST(ErrorMetrics, AnErrorThatNeverComesDownHasNoSettlingTime) {
  const ErrorMetrics m = ComputeErrorMetrics(Samples([](double) { return 0.2; }), 1.0, 0.52);
  EXPECT_NEAR(m.steady_rms_m, 0.2, 1e-14);  // the sum of 1001 squares, rounded
  EXPECT_DOUBLE_EQ(m.settle_band_m, 0.4);
  EXPECT_TRUE(std::isnan(m.settle_time_sec));
  EXPECT_TRUE(std::isnan(m.settle_after_switch_sec));
  // A periodic error of constant size: the same.
  EXPECT_TRUE(std::isnan(
      ComputeErrorMetrics(Samples([](double t) { return 0.05 * std::sin(2 * M_PI * t); }), 1.0, -1).settle_time_sec));
}

// An error that never leaves the 1 mm floor is settled from the start.
TEST(ErrorMetrics, AnErrorInsideTheFloorIsSettledAtOnce) {
  const ErrorMetrics m = ComputeErrorMetrics(Samples([](double t) { return 5e-4 * std::cos(t); }), 1.0, -1);
  EXPECT_EQ(m.settle_band_m, 1e-3);
  EXPECT_EQ(m.settle_time_sec, 0.0);
}

}  // namespace
}  // namespace mrvs::summary
