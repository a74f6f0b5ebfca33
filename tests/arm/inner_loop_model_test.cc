// The exact sampled model of the 1 ms loop against the simulator (nonlinear arm, DOB, workspace PD):
// for small commands the two agree to second order in the command's size, while continuous eq (26)
// (discretised exactly) differs measurably. The 10-state linearisation reduces to it in the nominal case
// and follows the simulator with an inertia mismatch and a payload.
#include "mrvs/arm/inner_loop_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "mrvs/arm/simulator.h"

namespace mrvs::arm {
namespace {

constexpr double kH = 1e-3;
constexpr int kSteps = 2000;

// A small command on both axes: steps plus sines at several frequencies (different on each axis).
Eigen::Vector2d Command(int k, double amplitude) {
  const double t = k * kH;
  return amplitude * Eigen::Vector2d((t > 0.1 ? 0.6 : 0.0) + 0.3 * std::sin(2 * M_PI * 3.0 * t) +
                                         0.2 * std::sin(2 * M_PI * 17.0 * t),
                                     (t > 0.4 ? -0.5 : 0.0) + 0.4 * std::sin(2 * M_PI * 7.0 * t + 1.0));
}

struct Errors {
  double sampled = 0.0, continuous = 0.0, linearised = 0.0, peak = 0.0;
};

Errors Compare(const ArmParams& p, double amplitude) {
  ArmSimulator sim(p, kH);
  const Eigen::Vector2d x0 = sim.state().p_WC_m;
  const AxisModel ax[2] = {SampledInnerLoopAxisModel(p, kH, 0), SampledInnerLoopAxisModel(p, kH, 1)};
  // Eq (26) discretised exactly (zero-order hold of the command) as the alternative hypothesis.
  Eigen::Matrix3d aug = Eigen::Matrix3d::Zero();
  aug << 0, 1, 0, -900, -60, 900, 0, 0, 0;
  const Eigen::Matrix3d e = (aug * kH).exp();
  const Eigen::Matrix2d Ac = e.block<2, 2>(0, 0);
  const Eigen::Vector2d bc = e.block<2, 1>(0, 2);
  const InnerLoopModel lin = LinearizedInnerLoop(p, kH);
  Eigen::Vector2d s[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  Eigen::Vector2d sc[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  Eigen::VectorXd z = Eigen::VectorXd::Zero(10);
  Errors err;
  for (int k = 0; k < kSteps; ++k) {
    const Eigen::Vector2d y = sim.state().p_WC_m - x0;
    const Eigen::Vector2d y_lin = lin.C * z;
    for (int a = 0; a < 2; ++a) {
      err.sampled = std::max(err.sampled, std::fabs(y(a) - (ax[a].c * s[a])(0)));
      err.continuous = std::max(err.continuous, std::fabs(y(a) - sc[a](0)));
      err.peak = std::max(err.peak, std::fabs(y(a)));
    }
    err.linearised = std::max(err.linearised, (y - y_lin).cwiseAbs().maxCoeff());
    const Eigen::Vector2d r = Command(k, amplitude);
    for (int a = 0; a < 2; ++a) {
      s[a] = ax[a].A * s[a] + ax[a].b * r(a);
      sc[a] = Ac * sc[a] + bc * r(a);
    }
    z = lin.A * z + lin.B * r;
    sim.Step(x0 + r);
  }
  return err;
}

TEST(SampledInnerLoop, MatchesTheSimulatorToSecondOrderInTheCommand) {
  const ArmParams p;  // nominal: the model's own case
  const Errors big = Compare(p, 2e-3), small = Compare(p, 1e-3);
  std::printf("2 mm commands: |sim - sampled| %.3g m, |sim - eq 26| %.3g m (peak %.3g m)\n", big.sampled,
              big.continuous, big.peak);
  std::printf("1 mm commands: |sim - sampled| %.3g m, |sim - eq 26| %.3g m\n", small.sampled, small.continuous);
  // What is left is the arm's nonlinearity (Coriolis and the change of M and J inside one period),
  // quadratic in the motion: halving the command quarters it (3.5..4.5 allows the cubic terms).
  EXPECT_GT(big.sampled / small.sampled, 3.5);
  EXPECT_LT(big.sampled / small.sampled, 4.5);
  // And it is tiny: below 1e-5 of the motion at 1 mm.
  EXPECT_LT(small.sampled, 1e-5 * small.peak);
  // Eq (26) misses by a first-order amount: the 1 ms hold inside the loop (the same at both sizes,
  // relative to the motion), orders of magnitude above the sampled model's residual.
  EXPECT_GT(small.continuous, 1e-3 * small.peak);
  EXPECT_GT(small.continuous, 100.0 * small.sampled);
}

TEST(SampledInnerLoop, LinearisationReducesToTheAxisModelInTheNominalCase) {
  const ArmParams p;
  const InnerLoopModel lin = LinearizedInnerLoop(p, kH);
  const AxisModel ax = SampledInnerLoopAxisModel(p, kH, 0), ay = SampledInnerLoopAxisModel(p, kH, 1);
  for (double f : {0.1, 1.0, 10.0, 50.0, 200.0}) {
    ASSERT_EQ(lin.A.rows(), 10);
    const Eigen::Matrix2cd g = FrequencyResponse(lin, f);
    // Both are exact linear algebra on the same loop: agreement to round-off of a 10 x 10 solve.
    EXPECT_NEAR(std::abs(g(0, 0) - FrequencyResponse(ax, f)), 0.0, 1e-10) << f;
    EXPECT_NEAR(std::abs(g(1, 1) - FrequencyResponse(ay, f)), 0.0, 1e-10) << f;
    EXPECT_NEAR(std::abs(g(0, 1)), 0.0, 1e-10) << f;  // decoupled
    EXPECT_NEAR(std::abs(g(1, 0)), 0.0, 1e-10) << f;
  }
  // Steady state: the PD loop has unit DC gain.
  EXPECT_NEAR(std::abs(FrequencyResponse(ax, 0.0) - 1.0), 0.0, 1e-12);
}

TEST(SampledInnerLoop, LinearisationFollowsTheSimulatorWithMismatchAndPayload) {
  for (const bool dob : {true, false}) {
    ArmParams p;
    p.nominal_inertia_scale = 0.8;
    p.payload_kg = 0.25;
    p.viscous_friction_nms = {0.3, 0.1};
    p.dob_enabled = dob;
    const Errors big = Compare(p, 2e-3), small = Compare(p, 1e-3);
    // Exact to first order: the residual is quadratic in the command, as above.
    EXPECT_GT(big.linearised / small.linearised, 3.5) << dob;
    EXPECT_LT(big.linearised / small.linearised, 4.5) << dob;
    EXPECT_LT(small.linearised, 1e-4 * small.peak) << dob;
    // And the nominal sampled model does not describe this arm: the mismatch shows at first order.
    EXPECT_GT(small.sampled, 10.0 * small.linearised) << dob;
  }
}

TEST(SampledInnerLoop, AxisModelEntries) {
  ArmParams p;
  p.workspace_kp = {400.0, 900.0};
  p.workspace_kd = {40.0, 60.0};
  const AxisModel m = SampledInnerLoopAxisModel(p, 2e-3, 0);
  EXPECT_DOUBLE_EQ(m.period_sec, 2e-3);
  EXPECT_DOUBLE_EQ(m.A(0, 0), 1 - 400 * 4e-6 / 2);
  EXPECT_DOUBLE_EQ(m.A(0, 1), 2e-3 - 40 * 4e-6 / 2);
  EXPECT_DOUBLE_EQ(m.A(1, 0), -400 * 2e-3);
  EXPECT_DOUBLE_EQ(m.A(1, 1), 1 - 40 * 2e-3);
  EXPECT_DOUBLE_EQ(m.b(0), 400 * 4e-6 / 2);
  EXPECT_DOUBLE_EQ(m.b(1), 400 * 2e-3);
  EXPECT_EQ(m.c, Eigen::RowVector2d(1, 0));
}

}  // namespace
}  // namespace mrvs::arm
