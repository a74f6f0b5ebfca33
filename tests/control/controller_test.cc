// The running controllers: the pre/post slot bookkeeping, Reset, missing measurements, the disturbance
// estimate, and the feedforward switch.
#include "mrvs/control/controller.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mrvs/control/analysis.h"
#include "mrvs/control/visual_axis.h"

namespace mrvs::control {
namespace {

const PlantParams kPlant;
constexpr double kW0 = 2.0 * M_PI;  // T0 = 1 s

// The paper's circle, one axis: X_o = c + r cos(w0 t).
AxisTarget Circle() {
  return {[](double t) { return 0.2854 + 0.1 * std::cos(kW0 * t); },
          [](double t) { return -0.1 * kW0 * std::sin(kW0 * t); }};
}

ControllerParams Params(ControllerType type) {
  ControllerParams c;
  c.type = type;
  return c;
}

TEST(Controller, PreSlotsComeFromTheStepBefore) {
  TimingParams t;
  t.measurement_delay_sec = 0.015;  // slots starting at 0 and 10 ms are pre
  auto ctrl = MakeController(DesignController(kPlant, t, Params(ControllerType::kMultirateFeedbackRepetitive)));
  EXPECT_EQ(ctrl->pre_slots(), (std::vector<bool>{true, true, false, false}));
  ctrl->Reset(0.25);
  EXPECT_EQ(ctrl->initial_inputs(), Eigen::VectorXd::Constant(4, 0.25));
  Eigen::VectorXd prev = ctrl->initial_inputs();
  for (int i = 0; i < 20; ++i) {
    const Eigen::VectorXd out = ctrl->Step(0.01 * std::sin(0.3 * i));
    const Eigen::VectorXd& u = ctrl->frame_inputs();
    for (int j = 0; j < 4; ++j) EXPECT_EQ(u[j], ctrl->pre_slot(j) ? prev[j] : out[j]) << "frame " << i;
    prev = out;
  }
  EXPECT_EQ(ctrl->frame(), 20);
}

TEST(Controller, OutputsAreOffsetByTheOperatingPoint) {
  // The design is linear about rest: the same measurements give outputs shifted by the operating point.
  auto a = MakeController(DesignController(kPlant, TimingParams{}, Params(ControllerType::kMultirate)));
  auto b = MakeController(DesignController(kPlant, TimingParams{}, Params(ControllerType::kMultirate)));
  a->Reset(0.0);
  b->Reset(0.3);
  for (int i = 0; i < 10; ++i) {
    const double y = 0.02 * std::cos(0.7 * i);
    const Eigen::VectorXd ua = a->Step(y);
    const Eigen::VectorXd ub = b->Step(y);
    EXPECT_LT((ub - ua - Eigen::VectorXd::Constant(4, 0.3)).norm(), 1e-15);
  }
}

// After a run that went past the feedforward switch, with missing measurements, Reset leaves no trace
// of it: every state of the run is back at rest, and what is only scratch is written before it is read.
void ExpectResetRunsLikeAFreshController(Controller* used, Controller* fresh) {
  used->Reset(0.1);
  for (int i = 0; i < 40; ++i) used->Step(0.02 * std::cos(0.4 * i), i % 7 != 3);
  used->Reset(-0.2);
  fresh->Reset(-0.2);
  EXPECT_EQ(used->initial_inputs(), fresh->initial_inputs());
  EXPECT_EQ(used->disturbance_estimate(), fresh->disturbance_estimate());
  for (int i = 0; i < 40; ++i) {
    const double y = 0.01 * std::sin(0.3 * i);
    const bool valid = i % 5 != 0;  // frame 0 too: its prediction is the reset state's
    const Eigen::VectorXd out = used->Step(y, valid);
    EXPECT_EQ(out, fresh->Step(y, valid)) << "frame " << i;
    EXPECT_EQ(used->frame_inputs(), fresh->frame_inputs()) << "frame " << i;
    EXPECT_EQ(used->used_measurement(), fresh->used_measurement()) << "frame " << i;
    EXPECT_EQ(used->disturbance_estimate(), fresh->disturbance_estimate()) << "frame " << i;
    EXPECT_EQ(used->switched(), fresh->switched()) << "frame " << i;
  }
}

TEST(Controller, ResetRunsLikeAFreshController) {
  for (double delay : {0.0, 0.015}) {
    TimingParams t;
    t.measurement_delay_sec = delay;
    for (ControllerType type :
         {ControllerType::kSingleRate, ControllerType::kMultirate, ControllerType::kMultirateFeedbackRepetitive,
          ControllerType::kMultirateFeedforwardRepetitive}) {
      SCOPED_TRACE(std::string(ControllerTypeName(type)) + " delay " + std::to_string(delay));
      const ControllerDesign d = DesignController(kPlant, t, Params(type));  // feedforward: switch at frame 13
      auto used = MakeController(d), fresh = MakeController(d);
      ExpectResetRunsLikeAFreshController(used.get(), fresh.get());
      EXPECT_EQ(used->switched(), type == ControllerType::kMultirateFeedforwardRepetitive);
    }
    // The feedforward controller's Gopinath estimator option (its state is not the Kalman filter's).
    SCOPED_TRACE("Gopinath estimator, delay " + std::to_string(delay));
    DesignOptions o;
    o.delay_sec = delay;
    DisturbanceModel m;
    m.harmonics = {1, 3, 5};
    const FeedforwardDesign f = DesignFeedforward(AxisErrorSystem(kPlant), m, MultirateTiming::FromParams(t, 2), o,
                                                  {-80.0}, 1.0, EstimatorKind::kGopinath);  // switch at frame 25
    auto used = MakeController(f), fresh = MakeController(f);
    ExpectResetRunsLikeAFreshController(used.get(), fresh.get());
    EXPECT_TRUE(used->switched());
  }
}

// Runs the exact loop for 8 s twice, the second time with frame `drop` missing: once the observer has
// converged, its prediction is the measurement itself, and the loop goes on unchanged.
void ExpectDropIsHarmless(ControllerType type, double delay_sec) {
  SCOPED_TRACE(std::string(ControllerTypeName(type)) + " delay " + std::to_string(delay_sec));
  TimingParams t;
  t.measurement_delay_sec = delay_sec;
  ControllerParams c = Params(type);
  c.switch_time_sec = 2.0;  // feedforward: latch a fully converged estimate, so its model is exact too
  const ControllerDesign d = DesignController(kPlant, t, c);
  const int drop = 150;  // t = 6 s: every transient has decayed below 1e-15
  auto a = MakeController(d), b = MakeController(d);
  AxisSimulation full(kPlant, Circle(), 0.2854), dropped(kPlant, Circle(), 0.2854);
  dropped.missing_frames = {drop};
  full.Run(a.get(), 8.0);
  dropped.Run(b.get(), 8.0);
  double max_diff = 0.0, max_e = 0.0;
  for (int k = 0; k <= 2000; ++k) {
    const double tk = 6.0 + 1e-3 * k;
    max_diff = std::max(max_diff, std::fabs(full.Error(tk) - dropped.Error(tk)));
    max_e = std::max(max_e, std::fabs(full.Error(tk)));
  }
  // Round-off of the prediction (1e-15 m) through a stable loop.
  EXPECT_LT(max_diff, 1e-13);
  EXPECT_GT(max_e, 1e-7);  // the error itself is not zero between the rejection points
}

TEST(Controller, MissingMeasurementIsReplacedByItsPrediction) {
  ExpectDropIsHarmless(ControllerType::kMultirateFeedbackRepetitive, 0.0);
  ExpectDropIsHarmless(ControllerType::kSingleRate, 0.0);
  ExpectDropIsHarmless(ControllerType::kMultirateFeedbackRepetitive, 0.01);
  ExpectDropIsHarmless(ControllerType::kMultirateFeedforwardRepetitive, 0.0);
}

TEST(Controller, DisturbanceEstimateIsTheEquivalentInputDisturbance) {
  // For the circle, d = (X_o'' + kd X_o' + kp X_o) / kp (visual_axis.h); the converged observer estimates
  // it exactly at the sampling instants.
  for (ControllerType type : {ControllerType::kMultirateFeedbackRepetitive, ControllerType::kSingleRate,
                              ControllerType::kMultirateFeedforwardRepetitive}) {
    SCOPED_TRACE(ControllerTypeName(type));
    ControllerParams c = Params(type);
    c.switch_time_sec = 2.0;  // feedforward: the latched estimate is then converged to round-off
    auto ctrl = MakeController(DesignController(kPlant, TimingParams{}, c));
    ctrl->Reset(0.2854);
    AxisSimulation sim(kPlant, Circle(), 0.2854);
    sim.Run(ctrl.get(), 6.0);
    // The last Step was frame 149 (t = 5.96 s). Its estimate is relative to the operating point.
    const double t = 149 * 0.04;
    const double x = 0.2854 + 0.1 * std::cos(kW0 * t), v = -0.1 * kW0 * std::sin(kW0 * t),
                 a = -0.1 * kW0 * kW0 * std::cos(kW0 * t);
    const double d = EquivalentInputDisturbance(kPlant, x, v, a) - 0.2854;
    // Round-off of the converged observer and of the latched, propagated estimate (1e-13 observed).
    EXPECT_NEAR(ctrl->disturbance_estimate(), d, 1e-11);
  }
}

TEST(Controller, FeedforwardSwitchesAtTheFirstSamplingInstantAtOrAfterT0) {
  ControllerParams c = Params(ControllerType::kMultirateFeedforwardRepetitive);
  c.switch_time_sec = 0.5;  // 12.5 frames: the switch frame is 13
  auto ctrl = MakeController(DesignController(kPlant, TimingParams{}, c));
  ctrl->Reset();
  for (int i = 0; i < 13; ++i) {
    ctrl->Step(0.01);
    EXPECT_FALSE(ctrl->switched()) << "frame " << i;
  }
  ctrl->Step(0.01);
  EXPECT_TRUE(ctrl->switched());
  // With delay the switch frame's pre slots are decided one step earlier, so the latch comes then.
  TimingParams delayed;
  delayed.measurement_delay_sec = 0.02;
  c.switch_time_sec = 1.0;  // frame 25; the estimator converges by then (12 fewer updates than without delay)
  auto d = MakeController(DesignController(kPlant, delayed, c));
  d->Reset();
  for (int i = 0; i < 24; ++i) d->Step(0.01);
  EXPECT_FALSE(d->switched());
  d->Step(0.01);  // frame 24 decides frame 25's pre slots
  EXPECT_TRUE(d->switched());
}

}  // namespace
}  // namespace mrvs::control
