// The RK4 integrator: its order (halving the step divides the error over one period by 16) and the size
// of its error at the default one step per 1 ms period, against a 64-substep reference, on a fast
// controlled motion.
#include "mrvs/arm/integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "mrvs/arm/simulator.h"

namespace mrvs::arm {
namespace {

TEST(Integrator, FourthOrderOverOnePeriod) {
  ArmParams p;
  p.payload_kg = 0.5;
  const ArmModel m = ArmModel::True(p);
  JointState start;
  start.q_rad = {0.3, 1.6};
  start.qd_rad_per_sec = {4.0, -6.0};  // much faster than any tracking motion, to make the error visible
  const Eigen::Vector2d tau(20.0, -8.0);
  const double h = 0.02;  // a long period, so the error stands well above round-off
  JointState ref = start;
  IntegrateHeldTorque(m, tau, h, 512, &ref);
  double err[3];
  for (int i = 0; i < 3; ++i) {
    JointState s = start;
    IntegrateHeldTorque(m, tau, h, 1 << i, &s);
    err[i] = (s.qd_rad_per_sec - ref.qd_rad_per_sec).norm() + (s.q_rad - ref.q_rad).norm();
  }
  // n steps of h/n: error ~ n (h/n)^5 = h^5 / n^4, so each halving divides it by 16 (asymptotically;
  // 12..20 allows the next term of the expansion).
  EXPECT_GT(err[0] / err[1], 12.0);
  EXPECT_LT(err[0] / err[1], 20.0);
  EXPECT_GT(err[1] / err[2], 12.0);
  EXPECT_LT(err[1] / err[2], 20.0);
}

TEST(Integrator, OneStepPerMillisecondIsAccurateOnAControlledMotion) {
  // A 10 cm step of the workspace command: the arm accelerates at the torque limits, the hardest case
  // for the integrator in normal use. Reference: 64 RK4 steps per period.
  ArmParams coarse, fine;
  fine.integrator_substeps = 64;
  ArmSimulator a(coarse, 1e-3), b(fine, 1e-3);
  const Eigen::Vector2d target = a.state().p_WC_m + Eigen::Vector2d(-0.1, 0.05);
  double worst_m = 0.0;
  for (int k = 0; k < 1000; ++k) {
    a.Step(target);
    b.Step(target);
    worst_m = std::max(worst_m, (a.state().p_WC_m - b.state().p_WC_m).norm());
  }
  std::printf("10 cm step, 1 s: max |p_WC(1 RK4 step) - p_WC(64 steps)| = %.3g m\n", worst_m);
  // docs/ARM.md quotes this number; the loop's own scale is metres, the visual loop resolves ~1e-5 m.
  EXPECT_LT(worst_m, 1e-9);
}

}  // namespace
}  // namespace mrvs::arm
