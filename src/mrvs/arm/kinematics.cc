#include "mrvs/arm/kinematics.h"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"

namespace mrvs::arm {

Eigen::Vector2d ForwardKinematics(const ArmParams& p, const Eigen::Vector2d& q) {
  const double l1 = p.link_lengths_m[0], l2 = p.link_lengths_m[1];
  const double q12 = q(0) + q(1);
  return {l1 * std::cos(q(0)) + l2 * std::cos(q12), l1 * std::sin(q(0)) + l2 * std::sin(q12)};
}

Eigen::Matrix2d Jacobian(const ArmParams& p, const Eigen::Vector2d& q) {
  const double l1 = p.link_lengths_m[0], l2 = p.link_lengths_m[1];
  const double q12 = q(0) + q(1);
  const double s1 = std::sin(q(0)), c1 = std::cos(q(0)), s12 = std::sin(q12), c12 = std::cos(q12);
  Eigen::Matrix2d j;
  j << -l1 * s1 - l2 * s12, -l2 * s12,  //
      l1 * c1 + l2 * c12, l2 * c12;
  return j;
}

Eigen::Matrix2d JacobianDot(const ArmParams& p, const Eigen::Vector2d& q, const Eigen::Vector2d& qd) {
  const double l1 = p.link_lengths_m[0], l2 = p.link_lengths_m[1];
  const double q12 = q(0) + q(1), w12 = qd(0) + qd(1);
  const double s1 = std::sin(q(0)), c1 = std::cos(q(0)), s12 = std::sin(q12), c12 = std::cos(q12);
  Eigen::Matrix2d jd;
  jd << -l1 * c1 * qd(0) - l2 * c12 * w12, -l2 * c12 * w12,  //
      -l1 * s1 * qd(0) - l2 * s12 * w12, -l2 * s12 * w12;
  return jd;
}

double Manipulability(const Eigen::Vector2d& q) { return std::fabs(std::sin(q(1))); }

double ElbowSign(const ArmParams& p) { return std::sin(p.initial_joint_rad[1]) < 0.0 ? -1.0 : 1.0; }

Eigen::Vector2d InverseKinematics(const ArmParams& p, const Eigen::Vector2d& p_WC_m) {
  const double l1 = p.link_lengths_m[0], l2 = p.link_lengths_m[1];
  const double r = p_WC_m.norm();
  const double lo = std::fabs(l1 - l2), hi = l1 + l2;
  if (!(r >= lo && r <= hi))
    throw UserError(fmt::format(
        "p_WC = ({}, {}) m is out of the arm's reach: |p_WC| = {} m, reach is [{}, {}] m (link_lengths_m)",
        FormatDouble(p_WC_m(0)), FormatDouble(p_WC_m(1)), FormatDouble(r), FormatDouble(lo), FormatDouble(hi)));
  // Law of cosines; the clamp only absorbs round-off at the boundary of the annulus.
  const double c2 = std::clamp((r * r - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0);
  const double q2 = ElbowSign(p) * std::acos(c2);
  const double q1 = std::atan2(p_WC_m(1), p_WC_m(0)) - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
  return {std::remainder(q1, 2.0 * M_PI), q2};
}

Reach WellConditionedReach(const ArmParams& p) {
  const double l1 = p.link_lengths_m[0], l2 = p.link_lengths_m[1];
  const double c_max = std::sqrt(std::max(0.0, 1.0 - p.min_manipulability * p.min_manipulability));
  return {std::sqrt(std::max(0.0, l1 * l1 + l2 * l2 - 2 * l1 * l2 * c_max)),
          std::sqrt(l1 * l1 + l2 * l2 + 2 * l1 * l2 * c_max)};
}

}  // namespace mrvs::arm
