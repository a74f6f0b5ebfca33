#include "mrvs/arm/model.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace mrvs::arm {

namespace {

struct Coefficients {
  double a1, a2, a3;
};

Coefficients Inertial(const ArmParams& p, double payload_kg) {
  const double l1 = p.link_lengths_m[0], l2 = p.link_lengths_m[1];
  const double m1 = p.masses_kg[0], m2 = p.masses_kg[1];
  const double lc1 = p.com_m[0], lc2 = p.com_m[1];
  const double a3 = p.inertias_kgm2[1] + p.rotor_inertias_kgm2[1] + m2 * lc2 * lc2 + payload_kg * l2 * l2;
  const double a2 = l1 * (m2 * lc2 + payload_kg * l2);
  const double a1 = p.inertias_kgm2[0] + p.rotor_inertias_kgm2[0] + m1 * lc1 * lc1 + (m2 + payload_kg) * l1 * l1 + a3;
  return {a1, a2, a3};
}

}  // namespace

ArmModel ArmModel::True(const ArmParams& p) {
  ArmModel m;
  const Coefficients c = Inertial(p, p.payload_kg);
  m.a1_ = c.a1;
  m.a2_ = c.a2;
  m.a3_ = c.a3;
  m.viscous_nms_ = {p.viscous_friction_nms[0], p.viscous_friction_nms[1]};
  m.coulomb_nm_ = {p.coulomb_friction_nm[0], p.coulomb_friction_nm[1]};
  m.coulomb_eps_rad_per_sec_ = p.coulomb_smoothing_rad_per_sec;
  m.has_friction_ = m.viscous_nms_.any() || m.coulomb_nm_.any();
  return m;
}

ArmModel ArmModel::Nominal(const ArmParams& p) {
  ArmModel m;
  const Coefficients c = Inertial(p, 0.0);
  const double s = p.nominal_inertia_scale;
  m.a1_ = s * c.a1;
  m.a2_ = s * c.a2;
  m.a3_ = s * c.a3;
  return m;
}

Eigen::Vector2d ArmModel::Friction(const Eigen::Vector2d& qd) const {
  if (!has_friction_) return Eigen::Vector2d::Zero();
  Eigen::Vector2d f;
  for (int i = 0; i < 2; ++i)
    f(i) = viscous_nms_(i) * qd(i) + coulomb_nm_(i) * std::tanh(qd(i) / coulomb_eps_rad_per_sec_);
  return f;
}

Eigen::Vector2d ArmModel::Acceleration(double q2_rad, const Eigen::Vector2d& qd, const Eigen::Vector2d& tau) const {
  const double c2 = std::cos(q2_rad), s2 = std::sin(q2_rad);
  const double m11 = a1_ + 2.0 * a2_ * c2, m12 = a3_ + a2_ * c2, m22 = a3_;
  const double h = a2_ * s2;
  Eigen::Vector2d r = tau - Eigen::Vector2d(-h * (2.0 * qd(0) * qd(1) + qd(1) * qd(1)), h * qd(0) * qd(0));
  if (has_friction_) r -= Friction(qd);
  const double inv_det = 1.0 / (m11 * m22 - m12 * m12);
  return {inv_det * (m22 * r(0) - m12 * r(1)), inv_det * (m11 * r(1) - m12 * r(0))};
}

double ArmModel::MinInertia() const {
  double lo = INFINITY;
  constexpr int kSamples = 720;  // q2 in [0, pi] every 0.25 degree; M depends on cos q2 only
  for (int i = 0; i <= kSamples; ++i) {
    const Eigen::Matrix2d m = MassMatrix(M_PI * i / kSamples);
    const double tr = m.trace(), det = m.determinant();
    lo = std::min(lo, 0.5 * tr - std::sqrt(std::max(0.0, 0.25 * tr * tr - det)));
  }
  return lo;
}

double ArmModel::MaxFrictionSlope() const {
  const Eigen::Vector2d slope = viscous_nms_ + coulomb_nm_ / coulomb_eps_rad_per_sec_;
  return slope.maxCoeff();
}

}  // namespace mrvs::arm
