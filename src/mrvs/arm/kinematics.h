#pragma once
// Kinematics of the two-link planar arm (Fig. 5). The camera sits at the end effector C, looking down at
// the target plane:
//
//   p_WC = [ l1 cos q1 + l2 cos(q1 + q2) ]      theta = q1 + q2   (eq 27)
//          [ l1 sin q1 + l2 sin(q1 + q2) ]
//
//   J(q) = d p_WC / d q,  det J = l1 l2 sin q2,  v_WC = J(q) q',  a_WC = J(q) q'' + J'(q, q') q'.
#include <Eigen/Core>

#include "mrvs/arm/params.h"

namespace mrvs::arm {

/// End-effector (camera) position p_WC [m].
Eigen::Vector2d ForwardKinematics(const ArmParams& p, const Eigen::Vector2d& q_rad);
/// J(q) = d p_WC / d q [m/rad].
Eigen::Matrix2d Jacobian(const ArmParams& p, const Eigen::Vector2d& q_rad);
/// dJ/dt along q' [m/(rad s)].
Eigen::Matrix2d JacobianDot(const ArmParams& p, const Eigen::Vector2d& q_rad, const Eigen::Vector2d& qd_rad_per_sec);
/// |det J| / (l1 l2) = |sin q2|: 1 with the elbow at a right angle, 0 at the straight or folded arm.
double Manipulability(const Eigen::Vector2d& q_rad);
/// +1 or -1: the sign of sin q2 at initial_joint_rad (the elbow branch the inverse kinematics keeps).
double ElbowSign(const ArmParams& p);

/// The well-conditioned reach: the annulus r_min <= |p_WC| <= r_max where |sin q2| >= min_manipulability
/// (|p| = sqrt(l1^2 + l2^2 + 2 l1 l2 cos q2)). The scenario's reach check and the arm's command clamp.
struct Reach {
  double r_min_m = 0.0, r_max_m = 0.0;
};
Reach WellConditionedReach(const ArmParams& p);

/// Joint angles that put the end effector at p_WC, on the elbow branch of the initial pose, with q1 in
/// [-pi, pi]. UserError when p_WC lies outside the annulus |l1 - l2| <= |p_WC| <= l1 + l2:
///   "p_WC = (x, y) m is out of the arm's reach: |p_WC| = r m, reach is [lo, hi] m (link_lengths_m)"
Eigen::Vector2d InverseKinematics(const ArmParams& p, const Eigen::Vector2d& p_WC_m);

}  // namespace mrvs::arm
