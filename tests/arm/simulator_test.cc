// ArmSimulator: rest, state outputs, the disturbance observer against a step torque, the steady error
// without it (computed independently from J and M), torque limits and near-singular commands (bounded,
// flagged, never NaN), and the design checks' messages.
#include "mrvs/arm/simulator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "mrvs/arm/kinematics.h"
#include "mrvs/arm/model.h"
#include "mrvs/common/error.h"

namespace mrvs::arm {
namespace {

constexpr double kH = 1e-3;

TEST(ArmSimulator, StartsAtRestAndStaysThereOnItsOwnPosition) {
  const ArmParams p;
  ArmSimulator sim(p, kH);
  const Eigen::Vector2d x0 = sim.state().p_WC_m;
  EXPECT_EQ(x0, ForwardKinematics(p, Eigen::Vector2d(0.3, 1.6)));
  for (int k = 0; k < 500; ++k) sim.Step(x0);
  // Zero error and zero velocity give exactly zero torque: the arm does not move at all.
  EXPECT_EQ(sim.state().q_rad, Eigen::Vector2d(0.3, 1.6));
  EXPECT_EQ(sim.state().tau_nm, Eigen::Vector2d::Zero());
  EXPECT_DOUBLE_EQ(sim.state().t_sec, 0.5);
  EXPECT_EQ(sim.steps(), 500);
}

TEST(ArmSimulator, OutputsAreConsistentWithTheJointState) {
  const ArmParams p;
  ArmSimulator sim(p, kH);
  const Eigen::Vector2d target = sim.state().p_WC_m + Eigen::Vector2d(0.03, -0.02);
  for (int k = 0; k < 100; ++k) sim.Step(target);
  const ArmState& s = sim.state();
  EXPECT_EQ(s.p_WC_m, ForwardKinematics(p, s.q_rad));
  EXPECT_NEAR((s.v_WC_m_per_sec - Jacobian(p, s.q_rad) * s.qd_rad_per_sec).norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(s.theta_rad, s.q_rad(0) + s.q_rad(1));
  EXPECT_GT(s.v_WC_m_per_sec.norm(), 0.01);  // it is really moving
}

TEST(ArmSimulator, ObserverRejectsAStepTorqueDisturbance) {
  const ArmParams p;  // DOB on, g = 300 rad/s
  ArmParams no_dob = p;
  no_dob.dob_enabled = false;
  ArmSimulator with(p, kH), without(no_dob, kH);
  const Eigen::Vector2d x0 = with.state().p_WC_m;
  const Eigen::Vector2d tau_ext(4.0, -2.0);
  with.SetExternalTorque(tau_ext);
  without.SetExternalTorque(tau_ext);
  double peak = 0.0;
  for (int k = 0; k < 2000; ++k) {
    with.Step(x0);
    without.Step(x0);
    peak = std::max(peak, (with.state().p_WC_m - x0).norm());
  }
  // Without the observer the PD settles where Kp (x0 - x) balances J M^-1 tau_ext (q'' = 0, q' = 0):
  // x - x0 = J M^-1 tau_ext / Kp, evaluated at the final pose (the offset itself moves J and M a little).
  const ArmState& s = without.state();
  const Eigen::Vector2d expected =
      Jacobian(p, s.q_rad) * without.true_model().MassMatrix(s.q_rad(1)).inverse() * tau_ext / 900.0;
  const double offset = (s.p_WC_m - x0).norm();
  EXPECT_NEAR((s.p_WC_m - x0 - expected).norm(), 0.0, 1e-9 * offset / 1e-3);  // settled to ~1e-9 relative
  EXPECT_GT(offset, 3e-3);                                                    // several millimetres
  // With it: the estimate converges to -tau_ext (the paper's u - d sign) and the error to zero. After
  // 2 s the slowest mode (the PD double pole at -30 rad/s) has decayed by ~1e-24: what is left is
  // round-off, far below 1e-9 of the uncompensated offset.
  EXPECT_NEAR((with.state().tau_dist_hat_nm + tau_ext).norm(), 0.0, 1e-9);
  EXPECT_LT((with.state().p_WC_m - x0).norm(), 1e-9 * offset);
  // During the transient the observer lets through about the disturbance's acceleration over g, times
  // the PD's low gain: the peak stays a small fraction of the uncompensated offset.
  EXPECT_LT(peak, 0.1 * offset);
  std::printf("step disturbance (4, -2) N m: offset without DOB %.4g m, peak with DOB %.4g m, final %.3g m\n", offset,
              peak, (with.state().p_WC_m - x0).norm());
}

TEST(ArmSimulator, TorqueLimitsHoldAndAreCounted) {
  ArmParams p;
  p.torque_limit_nm = {10.0, 4.0};
  ArmSimulator sim(p, kH);
  const Eigen::Vector2d target = sim.state().p_WC_m + Eigen::Vector2d(-0.15, 0.1);
  int flagged = 0;
  for (int k = 0; k < 3000; ++k) {
    sim.Step(target);
    EXPECT_LE(std::fabs(sim.state().tau_nm(0)), 10.0);
    EXPECT_LE(std::fabs(sim.state().tau_nm(1)), 4.0);
    flagged += sim.state().torque_saturated;
  }
  EXPECT_GT(sim.saturated_steps(), 10);
  EXPECT_EQ(sim.saturated_steps(), flagged);
  // Saturation only slows it down: no integrator winds up, it still arrives.
  EXPECT_LT((sim.state().p_WC_m - target).norm(), 1e-6);
}

TEST(ArmSimulator, CommandsOutOfReachGiveBoundedFlaggedMotion) {
  const ArmParams p;
  // The well-conditioned reach (|sin q2| >= 0.05), as in the scenario's reach check.
  const double c = std::sqrt(1 - 0.05 * 0.05);
  const double r_max = std::sqrt(0.16 + 0.09 + 2 * 0.12 * c), r_min = std::sqrt(0.16 + 0.09 - 2 * 0.12 * c);
  for (const Eigen::Vector2d& far : {Eigen::Vector2d(1.2, 0.3), Eigen::Vector2d(0.01, -0.02)}) {
    ArmSimulator sim(p, kH);
    double max_speed = 0.0;
    for (int k = 0; k < 5000; ++k) {
      sim.Step(far);
      const ArmState& s = sim.state();
      ASSERT_TRUE(s.q_rad.allFinite() && s.qd_rad_per_sec.allFinite() && s.tau_nm.allFinite());
      ASSERT_TRUE(s.command_clamped);
      max_speed = std::max(max_speed, s.qd_rad_per_sec.norm());
    }
    EXPECT_EQ(sim.clamped_steps(), 5000);
    EXPECT_GT(sim.saturated_steps(), 0);  // a big move at Kp = 900 asks for more than the motors give
    // It settles at the nearest well-conditioned point in the command's direction. Tolerance: the PD
    // has converged to round-off after 5 s (double pole at -30 rad/s).
    const Eigen::Vector2d goal = far.normalized() * std::clamp(far.norm(), r_min, r_max);
    EXPECT_NEAR((sim.state().p_WC_m - goal).norm(), 0.0, 1e-9) << far.transpose();
    // Bounded: the limits slow the move down; nothing spins up.
    EXPECT_LT(max_speed, 20.0);
    std::printf("command (%g, %g): %lld clamped, %lld saturated, %lld near-singular steps, max |q'| %.3g rad/s\n",
                far(0), far(1), static_cast<long long>(sim.clamped_steps()),
                static_cast<long long>(sim.saturated_steps()), static_cast<long long>(sim.near_singular_steps()),
                max_speed);
  }
}

TEST(ArmSimulator, NearSingularPosesAreFlaggedAndBounded) {
  // Lower the threshold so the arm may start almost straight (|sin q2| = 0.02 < 0.05 at the run's
  // threshold is only allowed by the scenario with a lower min_manipulability; the simulator takes it).
  ArmParams p;
  p.initial_joint_rad = {0.3, 0.02};
  ArmSimulator sim(p, kH);
  const Eigen::Vector2d x0 = sim.state().p_WC_m;
  for (int k = 0; k < 2000; ++k) {
    // Ask for motion along the singular (radial) direction, back and forth.
    sim.Step(x0 - 0.01 * std::sin(2 * M_PI * k * kH) * x0.normalized());
    ASSERT_TRUE(sim.state().q_rad.allFinite() && sim.state().tau_nm.allFinite());
  }
  EXPECT_GT(sim.near_singular_steps(), 0);
  EXPECT_LE(sim.state().qd_rad_per_sec.norm(), 20.0);
}

std::string DesignError(const ArmParams& p, double h = kH) {
  try {
    CheckArmDesign(p, h);
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

TEST(ArmSimulator, DesignChecksNameTheFields) {
  EXPECT_EQ(DesignError(ArmParams{}), "");
  ArmParams bad;
  bad.integrator_substeps = 0;  // invalid parameters: ArmParams::IsValid's rule (params_test.cc)
  EXPECT_EQ(DesignError(bad), "integrator_substeps = 0 must lie in [1, 1000]");
  EXPECT_THROW(ArmSimulator(bad, kH), UserError);
  EXPECT_EQ(DesignError(ArmParams{}, 0.0), "arm_period_sec = 0 must be positive");
  ArmParams fast;
  fast.workspace_kd = {2500.0, 60.0};  // Kd h = 2.5: the sampled PD is unstable
  const std::string e = DesignError(fast);
  EXPECT_EQ(e.substr(0, 101),
            "the arm's digital loop is unstable at initial_joint_rad: the spectral radius of its linearisation is ");
  EXPECT_THAT(e, ::testing::HasSubstr(" >= 1 (workspace_kp, workspace_kd, dob_cutoff_rad_per_sec, "
                                      "nominal_inertia_scale, payload_kg, arm_period_sec = 0.001)"))
      << e;
  ArmParams heavy;
  heavy.nominal_inertia_scale = 9.0;  // the DOB loop's gain 1 - 9 exceeds its limit 2 / (1 - lambda)
  EXPECT_THAT(DesignError(heavy), ::testing::HasSubstr("is unstable"));
  EXPECT_THROW(ArmSimulator(fast, kH), UserError);
}

TEST(ArmSimulator, FrictionRaisesTheIntegratorSubsteps) {
  ArmParams p;
  EXPECT_EQ(IntegratorSubsteps(p, kH), 1);
  // Coulomb 1 N m smoothed over 0.01 rad/s is a 100 N m s slope; over the smallest eigenvalue of M(q)
  // that is a mode of rate 100 / lambda_min, which RK4 must take in steps of at most 0.5 / rate.
  p.coulomb_friction_nm = {2.0, 1.0};
  const ArmModel m = ArmModel::True(p);
  const int expected = static_cast<int>(std::ceil(200.0 / m.MinInertia() * kH / 0.5));
  EXPECT_EQ(IntegratorSubsteps(p, kH), expected);
  EXPECT_GE(expected, 2);
  EXPECT_EQ(ArmSimulator(p, kH).substeps(), expected);
  p.integrator_substeps = 50;
  EXPECT_EQ(IntegratorSubsteps(p, kH), 50);  // a larger request is kept
}

TEST(ArmSimulator, FrictionTooStiffToIntegrateIsRefused) {
  ArmParams p;
  p.coulomb_friction_nm = {1.0, 1.0};
  p.coulomb_smoothing_rad_per_sec = 1e-9;  // a slope of 1e9 N m s: about 1e8 substeps per period
  const std::string e = DesignError(p);
  EXPECT_THAT(e, ::testing::HasSubstr("coulomb_friction_nm / coulomb_smoothing_rad_per_sec make the friction so stiff"))
      << e;
  EXPECT_THAT(e, ::testing::HasSubstr("more than the limit of 1000"));
  EXPECT_THROW(ArmSimulator(p, kH), UserError);
}

}  // namespace
}  // namespace mrvs::arm
