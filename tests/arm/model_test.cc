// The rigid-body model against independent computations: the kinetic energy summed link by link from
// the centre-of-mass velocities, and Coriolis/centrifugal torques from the Christoffel symbols of M(q)
// by finite differences. Energy and base momentum of the free arm are conserved by the integrator.
#include "mrvs/arm/model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mrvs/arm/integrator.h"

namespace mrvs::arm {
namespace {

ArmParams WithPayload() {
  ArmParams p;
  p.payload_kg = 0.7;
  return p;
}

// T of each body directly: link 1 rotates about the base, link 2 translates with its centre and rotates
// at q1' + q2', rotor 1 turns at q1', rotor 2 (at the elbow, fixed to link 2) at q1' + q2', the payload
// is a point at the end effector.
double KineticEnergyByBodies(const ArmParams& p, const Eigen::Vector2d& q, const Eigen::Vector2d& qd) {
  const double l1 = p.link_lengths_m[0], l2 = p.link_lengths_m[1];
  const double w1 = qd(0), w12 = qd(0) + qd(1);
  const Eigen::Vector2d e1(-std::sin(q(0)), std::cos(q(0)));         // d/dq1 of the unit vector of link 1
  const Eigen::Vector2d e12(-std::sin(q.sum()), std::cos(q.sum()));  // same for link 2
  const Eigen::Vector2d v_c1 = p.com_m[0] * w1 * e1;
  const Eigen::Vector2d v_c2 = l1 * w1 * e1 + p.com_m[1] * w12 * e12;
  const Eigen::Vector2d v_tip = l1 * w1 * e1 + l2 * w12 * e12;
  return 0.5 * p.masses_kg[0] * v_c1.squaredNorm() + 0.5 * p.inertias_kgm2[0] * w1 * w1 +
         0.5 * p.rotor_inertias_kgm2[0] * w1 * w1 + 0.5 * p.masses_kg[1] * v_c2.squaredNorm() +
         0.5 * p.inertias_kgm2[1] * w12 * w12 + 0.5 * p.rotor_inertias_kgm2[1] * w12 * w12 +
         0.5 * p.payload_kg * v_tip.squaredNorm();
}

TEST(ArmModel, KineticEnergyMatchesTheSumOverBodies) {
  const ArmParams p = WithPayload();
  const ArmModel m = ArmModel::True(p);
  for (double q2 : {-2.5, -0.3, 0.0, 1.6, 3.0})
    for (const Eigen::Vector2d& qd : {Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(-0.4, 2.0), Eigen::Vector2d(3, 1)}) {
      const Eigen::Vector2d q(0.7, q2);
      // Both are a handful of products of O(1) numbers: agreement to round-off.
      EXPECT_NEAR(m.KineticEnergy(q2, qd), KineticEnergyByBodies(p, q, qd), 1e-13);
    }
}

TEST(ArmModel, BiasMatchesChristoffelSymbols) {
  const ArmModel m = ArmModel::True(WithPayload());
  const double d = 1e-6;
  for (double q2 : {-2.0, 0.5, 1.6}) {
    // Only q2 enters M: dM/dq1 = 0, dM/dq2 by central differences (error ~1e-10).
    const Eigen::Matrix2d dM2 = (m.MassMatrix(q2 + d) - m.MassMatrix(q2 - d)) / (2 * d);
    const Eigen::Matrix2d dM[2] = {Eigen::Matrix2d::Zero(), dM2};
    const Eigen::Vector2d qd(1.7, -0.9);
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        for (int k = 0; k < 2; ++k) c(i) += 0.5 * (dM[k](i, j) + dM[j](i, k) - dM[i](j, k)) * qd(j) * qd(k);
    EXPECT_NEAR((m.Bias(q2, qd) - c).norm(), 0.0, 1e-8);
  }
}

TEST(ArmModel, NominalModelScalesInertiaAndDropsPayloadAndFriction) {
  ArmParams p = WithPayload();
  p.viscous_friction_nms = {0.5, 0.2};
  p.nominal_inertia_scale = 0.8;
  ArmParams bare = p;
  bare.payload_kg = 0.0;
  const ArmModel n = ArmModel::Nominal(p), t = ArmModel::True(bare);
  EXPECT_NEAR((n.MassMatrix(1.1) - 0.8 * t.MassMatrix(1.1)).norm(), 0.0, 1e-15);
  EXPECT_EQ(n.Friction(Eigen::Vector2d(1.0, 1.0)), Eigen::Vector2d::Zero());
}

TEST(ArmModel, FreeArmConservesEnergyAndBaseMomentumOverTenSeconds) {
  // No torque, no friction: T and p1 (q1 is cyclic) are invariants of the exact flow; what changes is
  // the RK4 error alone.
  const ArmModel m = ArmModel::True(WithPayload());
  JointState s;
  s.q_rad = {0.3, 1.6};
  s.qd_rad_per_sec = {2.0, -3.0};  // fast: the elbow swings through the straight pose
  const double T0 = m.KineticEnergy(s.q_rad(1), s.qd_rad_per_sec);
  const double p0 = m.BaseMomentum(s.q_rad(1), s.qd_rad_per_sec);
  double worst_T = 0.0, worst_p = 0.0;
  for (int k = 0; k < 10000; ++k) {  // 10 s at 1 ms, one RK4 step per period (the default)
    IntegrateHeldTorque(m, Eigen::Vector2d::Zero(), 1e-3, 1, &s);
    worst_T = std::max(worst_T, std::fabs(m.KineticEnergy(s.q_rad(1), s.qd_rad_per_sec) / T0 - 1.0));
    worst_p = std::max(worst_p, std::fabs(m.BaseMomentum(s.q_rad(1), s.qd_rad_per_sec) / p0 - 1.0));
  }
  // RK4 at h = 1 ms on motions of a few rad/s: local error ~ (w h)^5 ~ 1e-12, 1e4 steps: ~1e-9 at most.
  EXPECT_LT(worst_T, 1e-9);
  EXPECT_LT(worst_p, 1e-9);
  RecordProperty("energy_relative_drift", std::to_string(worst_T));
  std::printf("free arm, 10 s: max |T/T0 - 1| = %.3g, max |p1/p10 - 1| = %.3g\n", worst_T, worst_p);
}

}  // namespace
}  // namespace mrvs::arm
