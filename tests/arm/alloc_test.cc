// ArmSimulator::Step() must not allocate: every heap allocation of the process is counted
// (mrvs/test/alloc_counter.h).
#include <gtest/gtest.h>

#include <cmath>

#include "mrvs/arm/simulator.h"
#include "mrvs/test/alloc_counter.h"

namespace mrvs::arm {
namespace {

TEST(ArmStep, DoesNotAllocate) {
  for (bool dob : {true, false}) {
    SCOPED_TRACE(dob ? "with the observer" : "without the observer");
    ArmParams p;
    p.dob_enabled = dob;
    p.payload_kg = 0.3;  // a model mismatch for the observer to work on
    ArmSimulator arm(p, 0.001);
    const Eigen::Vector2d p0 = arm.state().p_WC_m;
    double sink = 0.0;
    const long n = test::AllocationsDuring([&] {
      for (int k = 0; k < 2000; ++k) {  // 2 s of a circle of 5 cm, with an external torque halfway
        const double t = 0.001 * k;
        if (k == 1000) arm.SetExternalTorque(Eigen::Vector2d(0.5, -0.2));
        arm.Step(p0 + 0.05 * Eigen::Vector2d(std::cos(2 * M_PI * t) - 1.0, std::sin(2 * M_PI * t)));
        sink += arm.state().p_WC_m.x();
      }
    });
    EXPECT_TRUE(std::isfinite(sink));
    EXPECT_EQ(n, 0);
  }
}

}  // namespace
}  // namespace mrvs::arm
