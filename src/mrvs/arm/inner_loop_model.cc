#include "mrvs/arm/inner_loop_model.h"

#include <cmath>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "mrvs/arm/kinematics.h"
#include "mrvs/arm/model.h"
#include "mrvs/arm/simulator.h"
#include "mrvs/common/error.h"
#include "mrvs/common/sampled_pd_loop.h"

namespace mrvs::arm {

AxisModel SampledInnerLoopAxisModel(const ArmParams& p, double h, int axis) {
  MRVS_CHECK(axis == 0 || axis == 1, "axis must be 0 (X) or 1 (Y)");
  MRVS_CHECK(h > 0.0, "the arm period must be positive");
  const SampledPdLoop loop = SampledPdLoopOf(p.workspace_kp[axis], p.workspace_kd[axis], h);
  AxisModel m;
  m.period_sec = h;
  m.A = loop.A;
  m.b = loop.b;
  m.c.resize(2);
  m.c << 1.0, 0.0;
  return m;
}

InnerLoopModel LinearizedInnerLoop(const ArmParams& p, double h) {
  MRVS_CHECK(h > 0.0, "the arm period must be positive");
  const Eigen::Vector2d q0(p.initial_joint_rad[0], p.initial_joint_rad[1]);
  const ArmModel truth = ArmModel::True(p), nominal = ArmModel::Nominal(p);
  const Eigen::Matrix2d M0 = truth.MassMatrix(q0(1)), Mn = nominal.MassMatrix(q0(1));
  const Eigen::Matrix2d J0 = Jacobian(p, q0);
  const Eigen::Matrix2d J0_inv = JacobianInverse(p, q0, J0);
  const Eigen::Matrix2d Kp = Eigen::Vector2d(p.workspace_kp[0], p.workspace_kp[1]).asDiagonal();
  const Eigen::Matrix2d Kd = Eigen::Vector2d(p.workspace_kd[0], p.workspace_kd[1]).asDiagonal();
  Eigen::Matrix2d D = Eigen::Matrix2d::Zero();  // d f / d q' at q' = 0
  for (int i = 0; i < 2; ++i)
    D(i, i) = p.viscous_friction_nms[i] + p.coulomb_friction_nm[i] / p.coulomb_smoothing_rad_per_sec;

  // Arm over one period with the torque held: exp of the augmented matrix [[Ac, Bc], [0, 0]] h.
  Eigen::Matrix<double, 6, 6> aug = Eigen::Matrix<double, 6, 6>::Zero();
  const Eigen::Matrix2d M0_inv = M0.inverse();
  aug.block<2, 2>(0, 2).setIdentity();
  aug.block<2, 2>(2, 2) = -M0_inv * D;
  aug.block<2, 2>(2, 4) = M0_inv;
  const Eigen::Matrix<double, 6, 6> e = (aug * h).exp();
  const Eigen::Matrix4d Ad = e.block<4, 4>(0, 0);
  const Eigen::Matrix<double, 4, 2> Bd = e.block<4, 2>(0, 4);

  // State z = (dq 0-1, qd 2-3, qd_prev 4-5, tau_prev 6-7, tau_hat_prev 8-9); input r (2).
  const double lambda = std::exp(-p.dob_cutoff_rad_per_sec * h);
  const double use_dob = p.dob_enabled ? 1.0 : 0.0;
  // d = tau_prev - Mn (qd - qd_prev) / h;  tau_hat = lambda tau_hat_prev + (1 - lambda) d
  Eigen::Matrix<double, 2, 10> T_hat = Eigen::Matrix<double, 2, 10>::Zero();
  T_hat.block<2, 2>(0, 2) = -(1.0 - lambda) * Mn / h;
  T_hat.block<2, 2>(0, 4) = (1.0 - lambda) * Mn / h;
  T_hat.block<2, 2>(0, 6) = (1.0 - lambda) * Eigen::Matrix2d::Identity();
  T_hat.block<2, 2>(0, 8) = lambda * Eigen::Matrix2d::Identity();
  // tau = Mn J0^-1 (Kp (r - J0 dq) - Kd J0 qd) + use_dob tau_hat
  const Eigen::Matrix2d G = Mn * J0_inv;
  Eigen::Matrix<double, 2, 10> T_z = use_dob * T_hat;
  T_z.block<2, 2>(0, 0) += -G * Kp * J0;
  T_z.block<2, 2>(0, 2) += -G * Kd * J0;
  const Eigen::Matrix2d T_r = G * Kp;

  InnerLoopModel m;
  m.period_sec = h;
  m.A = Eigen::MatrixXd::Zero(10, 10);
  m.B = Eigen::MatrixXd::Zero(10, 2);
  m.C = Eigen::MatrixXd::Zero(2, 10);
  m.A.block(0, 0, 4, 4) = Ad;
  m.A.block(0, 0, 4, 10) += Bd * T_z;
  m.B.block(0, 0, 4, 2) = Bd * T_r;
  m.A.block(4, 2, 2, 2).setIdentity();  // qd_prev+ = qd
  m.A.block(6, 0, 2, 10) = T_z;         // tau_prev+ = tau
  m.B.block(6, 0, 2, 2) = T_r;
  m.A.block(8, 0, 2, 10) = T_hat;  // tau_hat_prev+ = tau_hat
  m.C.block(0, 0, 2, 2) = J0;
  return m;
}

std::complex<double> FrequencyResponse(const AxisModel& m, double freq_hz) {
  const std::complex<double> z = std::polar(1.0, 2.0 * M_PI * freq_hz * m.period_sec);
  const Eigen::MatrixXcd zi_a =
      z * Eigen::MatrixXcd::Identity(m.A.rows(), m.A.cols()) - m.A.cast<std::complex<double>>();
  const Eigen::VectorXcd x = zi_a.partialPivLu().solve(m.b.cast<std::complex<double>>());
  return (m.c.cast<std::complex<double>>() * x)(0);
}

Eigen::Matrix2cd FrequencyResponse(const InnerLoopModel& m, double freq_hz) {
  const std::complex<double> z = std::polar(1.0, 2.0 * M_PI * freq_hz * m.period_sec);
  const Eigen::MatrixXcd zi_a =
      z * Eigen::MatrixXcd::Identity(m.A.rows(), m.A.cols()) - m.A.cast<std::complex<double>>();
  const Eigen::MatrixXcd x = zi_a.partialPivLu().solve(m.B.cast<std::complex<double>>());
  return m.C.cast<std::complex<double>>() * x;
}

std::complex<double> ContinuousPlantResponse(double kp, double kd, double freq_hz) {
  const std::complex<double> s(0.0, 2.0 * M_PI * freq_hz);
  return kp / (s * s + kd * s + kp);
}

}  // namespace mrvs::arm
