#include "mrvs/scenario/target.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mrvs::scenario {
namespace {

// Velocity against a central difference of Position (O(h^2) error ~ r w^3 h^2 ~ 1e-9 for h = 1e-5).
void ExpectVelocityMatches(const TargetParams& p) {
  TargetTrajectory traj(p);
  for (double t : {0.0, 0.1234, 0.5, 2.75}) {
    const double h = 1e-5;
    const Eigen::Vector2d fd = (traj.Position(t + h) - traj.Position(t - h)) / (2 * h);
    EXPECT_LT((fd - traj.Velocity(t)).norm(), 1e-6) << "t = " << t;
  }
}

TEST(Target, CircleHasConstantRadiusAndPeriod) {
  TargetParams p;
  p.center_m = {0.3, 0.4};
  p.radius_m = 0.1;
  p.period_sec = 1.0;
  TargetTrajectory traj(p);
  for (double t = 0; t < 2; t += 0.037) {
    EXPECT_NEAR((traj.Position(t) - Eigen::Vector2d(0.3, 0.4)).norm(), 0.1, 1e-15);
    EXPECT_NEAR((traj.Position(t + 1.0) - traj.Position(t)).norm(), 0.0, 1e-14);
  }
  EXPECT_NEAR(traj.Position(0).x(), 0.4, 1e-15);
  EXPECT_NEAR(traj.Position(0.25).y(), 0.5, 1e-15);
  ExpectVelocityMatches(p);
}

TEST(Target, SineAndHarmonics) {
  TargetParams s;
  s.type = TargetType::kSine;
  s.center_m = {0, 0};
  s.order = 3;
  s.amplitude_m = {0.05, 0.02};
  TargetTrajectory st(s);
  EXPECT_NEAR(st.Position(1.0 / 12).x(), 0.05, 1e-15);  // sin(3 * 2 pi / 12) = 1
  ExpectVelocityMatches(s);
  TargetParams h;
  h.type = TargetType::kHarmonics;
  h.center_m = {0.1, 0.2};
  h.terms = {{1, {0.1, 0.0}, {0, 0}}, {5, {0.01, 0.02}, {0.3, -0.2}}};
  TargetTrajectory ht(h);
  const double t = 0.37, w = 2 * M_PI;
  EXPECT_NEAR(ht.Position(t).x(), 0.1 + 0.1 * std::sin(w * t) + 0.01 * std::sin(5 * w * t + 0.3), 1e-15);
  EXPECT_NEAR(ht.Position(t).y(), 0.2 + 0.02 * std::sin(5 * w * t - 0.2), 1e-15);
  ExpectVelocityMatches(h);
}

}  // namespace
}  // namespace mrvs::scenario
