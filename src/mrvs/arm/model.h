#pragma once
// Rigid-body model of the two-link planar direct-drive arm of Fig. 5, moving in the horizontal world plane
// (gravity is along the optical axis and does no work):
//
//   M(q) q'' + c(q, q') + f(q') = tau
//
//   M(q) = [ a1 + 2 a2 cos q2   a3 + a2 cos q2 ]      c(q, q') = a2 sin q2 [ -(2 q1' q2' + q2'^2) ]
//          [ a3 + a2 cos q2     a3             ]                           [  q1'^2                 ]
//
//   a1 = I1 + Jr1 + m1 lc1^2 + (m2 + mp) l1^2 + a3
//   a2 = l1 (m2 lc2 + mp l2)
//   a3 = I2 + Jr2 + m2 lc2^2 + mp l2^2
//
// I_i: link inertia about its centre of mass, lc_i: distance of that centre from the joint, Jr_i: motor
// rotor inertia (rotor 2 sits at the elbow and turns with link 2), mp: point payload at the end effector.
// Friction f_i(q') = b_i q_i' + F_i tanh(q_i' / eps) (viscous + smoothed Coulomb).
//
// The same form serves as the true arm (payload and friction included) and as the nominal model used by
// the controller (every a_i times ArmParams::nominal_inertia_scale, no payload, no friction).
#include <cmath>

#include <Eigen/Core>

#include "mrvs/arm/params.h"

namespace mrvs::arm {

class ArmModel {
 public:
  /// The arm as simulated: links, rotors, payload, friction.
  static ArmModel True(const ArmParams& p);
  /// The model the DOB and the workspace controller know: scaled inertia, no payload, no friction.
  static ArmModel Nominal(const ArmParams& p);

  Eigen::Matrix2d MassMatrix(double q2_rad) const {
    const double c2 = a2_ * std::cos(q2_rad);
    Eigen::Matrix2d m;
    m << a1_ + 2.0 * c2, a3_ + c2, a3_ + c2, a3_;
    return m;
  }
  /// Coriolis and centrifugal torque c(q, q') [N m].
  Eigen::Vector2d Bias(double q2_rad, const Eigen::Vector2d& qd) const {
    const double h = a2_ * std::sin(q2_rad);
    return {-h * (2.0 * qd(0) * qd(1) + qd(1) * qd(1)), h * qd(0) * qd(0)};
  }
  /// Friction torque f(q') [N m] (zero for the nominal model).
  Eigen::Vector2d Friction(const Eigen::Vector2d& qd) const;
  /// q'' = M^-1 (tau - c - f), by the closed-form 2x2 inverse (det M >= a3 (a1 - a3) - a2^2 > 0).
  Eigen::Vector2d Acceleration(double q2_rad, const Eigen::Vector2d& qd, const Eigen::Vector2d& tau) const;
  /// T = 1/2 q'^T M(q) q' [J].
  double KineticEnergy(double q2_rad, const Eigen::Vector2d& qd) const { return 0.5 * qd.dot(MassMatrix(q2_rad) * qd); }
  /// Generalised momentum of the cyclic joint 1, p1 = M11 q1' + M12 q2' [N m s] (conserved when tau = 0).
  double BaseMomentum(double q2_rad, const Eigen::Vector2d& qd) const {
    const Eigen::Matrix2d m = MassMatrix(q2_rad);
    return m(0, 0) * qd(0) + m(0, 1) * qd(1);
  }
  /// Smallest eigenvalue of M(q) over all q2 (sampled finely) [kg m^2].
  double MinInertia() const;
  /// Largest friction slope d f_i / d q_i' (at q' = 0) over the two joints [N m s].
  double MaxFrictionSlope() const;

  double a1() const { return a1_; }
  double a2() const { return a2_; }
  double a3() const { return a3_; }

 private:
  double a1_ = 0, a2_ = 0, a3_ = 0;
  Eigen::Vector2d viscous_nms_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d coulomb_nm_ = Eigen::Vector2d::Zero();
  double coulomb_eps_rad_per_sec_ = 1.0;
  bool has_friction_ = false;
};

}  // namespace mrvs::arm
