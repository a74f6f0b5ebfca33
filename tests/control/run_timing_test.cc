#include "mrvs/control/run_timing.h"

#include <gtest/gtest.h>

#include "mrvs/common/periods.h"
#include "mrvs/control/lifting.h"

namespace mrvs::control {
namespace {

TEST(Periods, CountWholePeriodsGivenInDecimalSeconds) {
  // 0.04 / 0.001 is 39.99999999999999 in binary, 10 / 0.04 is 250.00000000000003: both are whole counts.
  EXPECT_EQ(WholePeriods(0.04, 0.001), 40);
  EXPECT_EQ(WholePeriods(10.0, 0.04), 250);
  EXPECT_EQ(WholePeriods(0.04, 0.01), 4);
}

TEST(Periods, CoverASpanWithTheSlackOfDecimalSeconds) {
  EXPECT_EQ(PeriodsCovering(0.5, 0.04), 13);   // 12.5 frames: the 13th frame instant is the first at or after
  EXPECT_EQ(PeriodsCovering(0.48, 0.04), 12);  // 11.999999999999998 in binary: exactly the 12th frame
  EXPECT_EQ(PeriodsCovering(0.012, 0.001), 12);
  EXPECT_EQ(PeriodsCovering(0.0105, 0.001), 11);
  EXPECT_EQ(PeriodsCovering(0.0, 0.04), 0);
}

TEST(RunTiming, CountsOfTheDefaultTiming) {
  const TimingParams t;  // Ty 40 ms, Tu 10 ms, h 1 ms, no delay
  const RunTiming r = RunTiming::Of(t, ControllerType::kMultirateFeedforwardRepetitive, 10.0, 0.5);
  EXPECT_EQ(r.N, 4);
  EXPECT_EQ(r.M, 2);  // N / n with the plant order n = 2
  EXPECT_EQ(r.nu, (std::vector<double>{0.5, 1.0}));
  EXPECT_EQ(r.mu, (std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0}));
  EXPECT_EQ(r.steps_per_frame, 40);
  EXPECT_EQ(r.steps_per_input, 10);
  EXPECT_EQ(r.delay_steps, 0);
  EXPECT_EQ(r.frames, 250);
  EXPECT_EQ(r.steps, 10000);
  EXPECT_EQ(r.switch_frame, 13);  // t0 = 0.5 s is 12.5 frames: the switch waits for frame 13, at 0.52 s
  EXPECT_DOUBLE_EQ(r.switch_instant_sec, 0.52);
}

TEST(RunTiming, SingleRateRejectsAtTheFrameInstantsOnly) {
  const RunTiming r = RunTiming::Of(TimingParams{}, ControllerType::kSingleRate, 2.0, 0.0);
  EXPECT_EQ(r.N, 4);  // the input period's multiplicity; the single-rate controller holds one input all frame
  EXPECT_EQ(r.M, 1);
  EXPECT_EQ(r.nu, (std::vector<double>{1.0}));
  EXPECT_EQ(r.frames, 50);
  EXPECT_EQ(r.switch_frame, 0);
}

TEST(RunTiming, GivenStatePointsDelayAndPeriods) {
  TimingParams t;
  t.output_period_sec = 0.06;
  t.input_period_sec = 0.01;
  t.arm_period_sec = 0.0005;
  t.measurement_delay_sec = 0.0123;  // 24.6 arm steps: the measurement is there from step 25 on
  t.nu = {0.25, 0.6};                // nu_1, nu_2 of M = 3; nu_3 = 1
  const RunTiming r = RunTiming::Of(t, ControllerType::kMultirateFeedbackRepetitive, 3.0, 0.5);
  EXPECT_EQ(r.N, 6);
  EXPECT_EQ(r.M, 3);
  EXPECT_EQ(r.nu, (std::vector<double>{0.25, 0.6, 1.0}));
  EXPECT_EQ(r.steps_per_frame, 120);
  EXPECT_EQ(r.steps_per_input, 20);
  EXPECT_EQ(r.delay_steps, 25);
  EXPECT_EQ(r.frames, 50);
  EXPECT_EQ(r.steps, 6000);
  EXPECT_EQ(r.switch_frame, 9);  // 0.5 / 0.06 = 8.33 frames
  EXPECT_EQ(r.FirstFrameAtOrAfter(0.54), 9);
  EXPECT_EQ(r.FirstFrameAtOrAfter(0.5401), 10);
}

// The design's grid is RunTiming's: the same mu and nu, for any plant order.
TEST(RunTiming, IsTheGridOfTheDesign) {
  TimingParams t;
  t.output_period_sec = 0.06;
  t.input_period_sec = 0.01;
  t.mu = {0.1, 0.2, 0.5, 0.7, 0.9};
  const RunTiming r = RunTiming::Frame(t, ControllerType::kMultirate, 3);
  EXPECT_EQ(r.M, 2);  // N / n = 6 / 3
  EXPECT_EQ(r.mu, (std::vector<double>{0.0, 0.1, 0.2, 0.5, 0.7, 0.9, 1.0}));
  const MultirateTiming g = MultirateTiming::FromParams(t, 3);
  EXPECT_EQ(g.mu, r.mu);
  EXPECT_EQ(g.nu, r.nu);
  EXPECT_EQ(g.N(), r.N);
  EXPECT_EQ(g.M(), r.M);
  EXPECT_EQ(RunTiming::Frame(t, ControllerType::kSingleRate).M, 1);
  EXPECT_EQ(RunTiming::Frame(t, ControllerType::kSingleRate).frames, 0) << "one frame: no run length";
}

}  // namespace
}  // namespace mrvs::control
