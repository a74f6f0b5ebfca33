// The parameter structs of the visual loop validate themselves (params.h): a default passes, and each
// broken rule is reported with the struct's own field, its value and the rule.
#include "mrvs/control/params.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "mrvs/control/disturbance.h"
#include "mrvs/test/test_util.h"

namespace mrvs::control {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(PlantParams, EachRuleNamesItsField) {
  EXPECT_EQ(test::BrokenRule(PlantParams{}), "");
  PlantParams p;
  p.model = "sampled_inner_loop";
  EXPECT_EQ(test::BrokenRule(p), "");
  p = {};
  p.kp = 0.0;
  EXPECT_EQ(test::BrokenRule(p), "kp = 0 must be positive");
  p = {};
  p.kp = kNaN;
  EXPECT_EQ(test::BrokenRule(p), "kp = nan must be positive");
  p = {};
  p.kd = -60.0;
  EXPECT_EQ(test::BrokenRule(p), "kd = -60 must be positive");
  p = {};
  p.model = "pid";
  EXPECT_EQ(test::BrokenRule(p), "model = pid must be one of: continuous, sampled_inner_loop");
  p = {};
  p.inner_loop_period_sec = 0.0;
  EXPECT_EQ(test::BrokenRule(p), "inner_loop_period_sec = 0 must be positive");
}

TEST(PlantParams, TheErrorNamesFieldValueAndRuleApart) {
  PlantParams p;
  p.kd = -1.0;
  ParamError e;
  ASSERT_FALSE(p.IsValid(&e));
  EXPECT_EQ(e.field, "kd");
  EXPECT_EQ(e.value, "-1");
  EXPECT_EQ(e.rule, "must be positive");
}

TEST(TimingParams, EachRuleNamesItsField) {
  EXPECT_EQ(test::BrokenRule(TimingParams{}), "");
  const auto with = [](auto change) {
    TimingParams t;
    change(t);
    return test::BrokenRule(t);
  };
  EXPECT_EQ(with([](TimingParams& t) { t.output_period_sec = 0.0; }), "output_period_sec = 0 must be positive");
  EXPECT_EQ(with([](TimingParams& t) { t.input_period_sec = -0.01; }), "input_period_sec = -0.01 must be positive");
  EXPECT_EQ(with([](TimingParams& t) { t.arm_period_sec = kNaN; }), "arm_period_sec = nan must be positive");
  EXPECT_EQ(with([](TimingParams& t) { t.input_period_sec = 0.015; }),
            "input_period_sec = 0.015 must divide output_period_sec = 0.04");
  EXPECT_EQ(with([](TimingParams& t) { t.input_period_sec = 0.08; }),
            "input_period_sec = 0.08 must divide output_period_sec = 0.04");
  EXPECT_EQ(with([](TimingParams& t) { t.arm_period_sec = 0.003; }),
            "arm_period_sec = 0.003 must divide input_period_sec = 0.01");
  EXPECT_EQ(with([](TimingParams& t) { t.measurement_delay_sec = -0.001; }),
            "measurement_delay_sec = -0.001 must lie in [0, output_period_sec = 0.04]");
  EXPECT_EQ(with([](TimingParams& t) { t.measurement_delay_sec = 0.04; }), "");  // Td = Ty is allowed
  EXPECT_EQ(with([](TimingParams& t) { t.measurement_delay_sec = 0.05; }),
            "measurement_delay_sec = 0.05 must lie in [0, output_period_sec = 0.04]");
  // Non-uniform timings: N - 1 = 3 values of mu, N / 2 - 1 = 1 of nu, strictly increasing inside (0, 1).
  EXPECT_EQ(with([](TimingParams& t) {
              t.mu = {0.2, 0.5, 0.9};
              t.nu = {0.4};
            }),
            "");
  EXPECT_EQ(with([](TimingParams& t) {
              t.mu = {0.25, 0.5};
            }),
            "mu = [0.25, 0.5] must list 3 fractions of the output period (or be empty for uniform)");
  EXPECT_EQ(with([](TimingParams& t) {
              t.mu = {0.5, 0.25, 0.75};
            }),
            "mu = [0.5, 0.25, 0.75] must be strictly increasing inside (0, 1)");
  EXPECT_EQ(with([](TimingParams& t) {
              t.nu = {0.4, 0.8};
            }),
            "nu = [0.4, 0.8] must list 1 fractions of the output period (or be empty for uniform)");
  EXPECT_EQ(with([](TimingParams& t) { t.nu = {1.0}; }), "nu = [1] must be strictly increasing inside (0, 1)");
}

TEST(TimingParams, RatiosFarBeyondTheIntRangeAreSafe) {
  // N = 4e298 is not bounded here (the scenario's limits do that), but checking it must not overflow.
  TimingParams t;
  t.input_period_sec = 1e-300;
  t.arm_period_sec = 1e-300;
  EXPECT_EQ(test::BrokenRule(t), "");
  t.mu = {0.5};
  EXPECT_EQ(test::BrokenRule(t),
            "mu = [0.5] must list 4e+298 fractions of the output period (or be empty for uniform)");
}

TEST(TimingParams, MultirateNeedsNAMultipleOfThePlantOrder) {
  TimingParams t;
  t.output_period_sec = 0.03;  // N = 3
  ASSERT_EQ(test::BrokenRule(t), "");
  ParamError e;
  EXPECT_TRUE(t.IsValidFor(ControllerType::kSingleRate, &e));
  for (ControllerType type : {ControllerType::kMultirate, ControllerType::kMultirateFeedbackRepetitive,
                              ControllerType::kMultirateFeedforwardRepetitive}) {
    ASSERT_FALSE(t.IsValidFor(type, &e));
    EXPECT_EQ(e.Message(),
              "input_period_sec = 0.01 gives N = output_period_sec / input_period_sec = 3, which must be a multiple "
              "of the plant order n = 2 (M = N / n) for a multirate controller");
  }
  EXPECT_TRUE(TimingParams{}.IsValidFor(ControllerType::kMultirate, nullptr));  // N = 4
}

TEST(ControllerParams, EachRuleNamesItsField) {
  EXPECT_EQ(test::BrokenRule(ControllerParams{}), "");
  const auto with = [](auto change) {
    ControllerParams c;
    change(c);
    return test::BrokenRule(c);
  };
  EXPECT_EQ(with([](ControllerParams& c) { c.harmonics = {1, 0}; }), "harmonics = [1, 0] must hold positive integers");
  EXPECT_EQ(with([](ControllerParams& c) {
              c.harmonics = {3, 1, 3};
            }),
            "harmonics = [3, 1, 3] must not repeat an order");
  for (ControllerType type :
       {ControllerType::kMultirateFeedbackRepetitive, ControllerType::kMultirateFeedforwardRepetitive})
    EXPECT_EQ(with([&](ControllerParams& c) {
                c.type = type;
                c.harmonics.clear();
              }),
              "harmonics = [] must list at least one order for a repetitive controller");
  for (ControllerType type : {ControllerType::kSingleRate, ControllerType::kMultirate})
    EXPECT_EQ(with([&](ControllerParams& c) {
                c.type = type;
                c.harmonics.clear();
              }),
              "");
  EXPECT_EQ(with([](ControllerParams& c) { c.base_period_sec = 0.0; }), "base_period_sec = 0 must be positive");
  EXPECT_EQ(with([](ControllerParams& c) { c.switch_time_sec = -1.0; }), "switch_time_sec = -1 must be non-negative");
  EXPECT_EQ(with([](ControllerParams& c) { c.switch_time_sec = INFINITY; }), "switch_time_sec = inf must be finite");
  EXPECT_EQ(with([](ControllerParams& c) { c.switch_time_sec = 0.0; }), "");
  EXPECT_EQ(with([](ControllerParams& c) {
              c.regulator_poles_rad_per_sec = {-10.0, 5.0};
            }),
            "regulator_poles_rad_per_sec = [-10, 5] must hold negative (stable) continuous-time poles [rad/s]");
  EXPECT_EQ(with([](ControllerParams& c) { c.observer_poles_rad_per_sec = {}; }),
            "observer_poles_rad_per_sec = [] must list at least one pole");
  EXPECT_EQ(with([](ControllerParams& c) {
              c.estimator_poles_rad_per_sec = {-80.0, -INFINITY};
            }),
            "estimator_poles_rad_per_sec = [-80, -inf] must hold negative (stable) continuous-time poles [rad/s]");
  EXPECT_EQ(with([](ControllerParams& c) { c.estimator_poles_rad_per_sec = {kNaN}; }),
            "estimator_poles_rad_per_sec = [nan] must hold negative (stable) continuous-time poles [rad/s]");
}

TEST(ControllerParams, HarmonicsLieBelowTheNyquistOrderOfTheTiming) {
  ControllerParams c;
  c.harmonics = {1, 12};
  ParamError e;
  EXPECT_TRUE(c.IsValidFor(TimingParams{}, &e));  // T0 / (2 Ty) = 12.5
  c.harmonics = {1, 13};
  ASSERT_FALSE(c.IsValidFor(TimingParams{}, &e));
  EXPECT_EQ(e.Message(),
            "harmonics = [1, 13] must lie below the Nyquist order of the output period Ty = 0.04 s: k < "
            "base_period_sec / (2 Ty) = 12.5 (k = 13)");
  TimingParams fast;
  fast.output_period_sec = 0.02;  // Nyquist order 25
  EXPECT_TRUE(c.IsValidFor(fast, &e));
}

TEST(DisturbanceModel, SharesTheHarmonicRules) {
  DisturbanceModel m;
  m.harmonics = {1, 3, 5};
  ParamError e;
  EXPECT_TRUE(m.IsValid(0.04, &e));
  m.base_period_sec = -1.0;
  ASSERT_FALSE(m.IsValid(0.04, &e));
  EXPECT_EQ(e.Message(), "base_period_sec = -1 must be positive");
  m.base_period_sec = 1.0;
  m.harmonics = {5, 5};
  ASSERT_FALSE(m.IsValid(0.04, &e));
  EXPECT_EQ(e.Message(), "harmonics = [5, 5] must not repeat an order");
  m.harmonics = {13};
  ASSERT_FALSE(m.IsValid(0.04, &e));
  EXPECT_EQ(e.rule,
            "must lie below the Nyquist order of the output period Ty = 0.04 s: k < base_period_sec / (2 Ty) "
            "= 12.5 (k = 13)");
}

}  // namespace
}  // namespace mrvs::control
