// Controller::Step() must not allocate: every heap allocation of the process is counted
// (mrvs/test/alloc_counter.h).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mrvs/control/controller.h"
#include "mrvs/test/alloc_counter.h"

namespace mrvs::control {
namespace {

long AllocationsDuring(Controller* c, int steps) {
  c->Reset(0.1);
  double sink = 0.0;
  const long n = test::AllocationsDuring([&] {
    for (int i = 0; i < steps; ++i) {
      const bool valid = i % 17 != 5;  // include missing measurements
      sink += c->Step(0.01 * std::sin(0.21 * i), valid)[0];
      sink += c->disturbance_estimate();
    }
  });
  EXPECT_TRUE(std::isfinite(sink));
  return n;
}

TEST(ControllerStep, DoesNotAllocate) {
  // The counter works: an allocation in the counted window is seen.
  std::vector<double>* probe = nullptr;
  EXPECT_GE(test::AllocationsDuring([&] { probe = new std::vector<double>(100); }), 1);
  delete probe;

  for (ControllerType type :
       {ControllerType::kSingleRate, ControllerType::kMultirate, ControllerType::kMultirateFeedbackRepetitive,
        ControllerType::kMultirateFeedforwardRepetitive}) {
    for (double delay : {0.0, 0.015}) {
      SCOPED_TRACE(std::string(ControllerTypeName(type)) + " delay " + std::to_string(delay));
      TimingParams t;
      t.measurement_delay_sec = delay;
      ControllerParams c;
      c.type = type;
      c.switch_time_sec = 1.0;  // the switch happens inside the counted window (frame 25 of 60)
      auto ctrl = MakeController(DesignController(PlantParams{}, t, c));
      EXPECT_EQ(AllocationsDuring(ctrl.get(), 60), 0);
      EXPECT_EQ(ctrl->switched(), type == ControllerType::kMultirateFeedforwardRepetitive);
    }
  }
}

}  // namespace
}  // namespace mrvs::control
