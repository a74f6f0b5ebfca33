#pragma once
// Exact linear models of the arm's 1 ms digital loop (simulator.h), for the visual-loop design and for
// checking eq (26).
//
// Continuous eq (26) treats the inner loop as P_c(s) = Kp / (s^2 + Kd s + Kp) per axis. The real loop is
// digital: the workspace PD samples x and x' every h = arm_period_sec and the torque (hence, in the nominal
// case, the workspace acceleration a_ref) is held over h. Each axis is then exactly, at the samples,
//
//   s[k+1] = A s[k] + b r[k],   y[k] = c s[k],   s = (x - x0, x'),  r = x_ref - x0 held over [k h, k h + h)
//
//   A = [ 1 - Kp h^2/2   h - Kd h^2/2 ]    b = [ Kp h^2/2 ]    c = [ 1  0 ]
//       [ -Kp h          1 - Kd h     ]        [ Kp h     ]
//
// (a double integrator under a zero-order hold, closed by the PD on the samples; no extra delay: the
// torque for [k h, k h + h) is computed from the samples at k h). The DOB adds nothing to it in the
// nominal case: its estimate stays at zero for small signals (its input d[k] is quadratic in q').
//
// LinearizedInnerLoop is the same loop with the arm as it really is (inertia mismatch, payload, friction,
// DOB on or off): the exact linearisation at rest at the initial pose, both axes together, 10 states.
#include <complex>

#include <Eigen/Core>

#include "mrvs/arm/params.h"

namespace mrvs::arm {

/// One workspace axis (0: X, 1: Y) of the nominal loop, discrete-time at period_sec.
struct AxisModel {
  double period_sec = 0.0;
  Eigen::MatrixXd A;     // 2 x 2
  Eigen::VectorXd b;     // 2
  Eigen::RowVectorXd c;  // 1 x 2
};

/// The model above, with Kp = workspace_kp[axis], Kd = workspace_kd[axis], h = arm_period_sec.
AxisModel SampledInnerLoopAxisModel(const ArmParams& p, double arm_period_sec, int axis);

/// Both axes, linearised at rest at p.initial_joint_rad, with the arm as it really is:
///   z[k+1] = A z[k] + B r[k],  y[k] = C z[k]
///   z = (dq, q', q'[k-1], tau[k-1], tau_dis_hat[k-1]) (10), r = x_ref - x0 (2), y = p_WC - x0 (2).
/// The arm's continuous linearisation M0 dq'' + D q' = tau (D: viscous friction plus the Coulomb
/// smoothing slope) is discretised exactly over h with the torque held. Saturation is not modelled.
struct InnerLoopModel {
  double period_sec = 0.0;
  Eigen::MatrixXd A;  // 10 x 10
  Eigen::MatrixXd B;  // 10 x 2
  Eigen::MatrixXd C;  // 2 x 10
};

InnerLoopModel LinearizedInnerLoop(const ArmParams& p, double arm_period_sec);

/// y/r at z = exp(j 2 pi f h).
std::complex<double> FrequencyResponse(const AxisModel& m, double freq_hz);
/// 2 x 2 matrix Y/R at z = exp(j 2 pi f h); column a is the response to a command on axis a.
Eigen::Matrix2cd FrequencyResponse(const InnerLoopModel& m, double freq_hz);
/// Eq (26), Kp / (s^2 + Kd s + Kp) at s = j 2 pi f.
std::complex<double> ContinuousPlantResponse(double kp, double kd, double freq_hz);

}  // namespace mrvs::arm
