#include "mrvs/arm/simulator.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>
#include <fmt/core.h>

#include "mrvs/arm/inner_loop_model.h"
#include "mrvs/arm/kinematics.h"
#include "mrvs/common/error.h"
#include "mrvs/common/format.h"

namespace mrvs::arm {

namespace {

constexpr double kMinDampingThreshold = 1e-3;  // floor of w_th, so that J^-1 stays bounded even with
                                               // min_manipulability = 0
// RK4 is stable for h * rate < 2.78 on the negative real axis; at 0.5 its error on that mode is ~4e-4
// per step relative, small against the friction's own modelling error.
constexpr double kMaxFrictionRateTimesStep = 0.5;

}  // namespace

Eigen::Matrix2d JacobianInverse(const ArmParams& p, const Eigen::Vector2d& q, const Eigen::Matrix2d& J) {
  const double w_th = std::max(p.min_manipulability, kMinDampingThreshold);
  const double w = Manipulability(q);
  const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
  if (w >= w_th) {
    Eigen::Matrix2d inv;
    inv << J(1, 1), -J(0, 1), -J(1, 0), J(0, 0);
    return inv / det;
  }
  const double l1 = p.link_lengths_m[0], l2 = p.link_lengths_m[1];
  const double s_th = l1 * l2 * w_th / (l1 + l2);
  const double r = w / w_th;
  const double damping2 = (1.0 - r * r) * s_th * s_th;
  Eigen::Matrix2d g = J * J.transpose();
  g.diagonal().array() += damping2;
  Eigen::Matrix2d g_inv;
  g_inv << g(1, 1), -g(0, 1), -g(1, 0), g(0, 0);
  return J.transpose() * (g_inv / (g(0, 0) * g(1, 1) - g(0, 1) * g(1, 0)));
}

// RK4 substeps per arm period that the stiffest friction mode needs (a double: it can be huge).
double NeededSubsteps(const ArmParams& p, double h) {
  const ArmModel truth = ArmModel::True(p);
  const double rate = truth.MaxFrictionSlope() / truth.MinInertia();  // fastest friction mode [1/s]
  return std::ceil(rate * h / kMaxFrictionRateTimesStep - 1e-9);
}

int IntegratorSubsteps(const ArmParams& p, double h) {
  return std::max(p.integrator_substeps, static_cast<int>(NeededSubsteps(p, h)));  // bounded by CheckArmDesign
}

void CheckArmDesign(const ArmParams& p, double h) {
  ParamError e;
  if (!p.IsValid(&e)) throw UserError(e.Message());
  if (!(h > 0.0 && std::isfinite(h)))
    throw UserError(fmt::format("arm_period_sec = {} must be positive", FormatDouble(h)));
  // Stiff Coulomb friction (a large coulomb_friction_nm over a small coulomb_smoothing_rad_per_sec) needs
  // ever more integrator substeps: beyond the most integrator_substeps may ask for, the run would take
  // practically forever.
  const double needed = NeededSubsteps(p, h);
  if (!(needed <= ArmParams::kMaxIntegratorSubsteps))
    throw UserError(fmt::format(
        "coulomb_friction_nm / coulomb_smoothing_rad_per_sec make the friction so stiff that the arm needs "
        "{} integrator substeps per period, more than the limit of {} (raise coulomb_smoothing_rad_per_sec)",
        FormatDouble(needed), ArmParams::kMaxIntegratorSubsteps));
  const InnerLoopModel lin = LinearizedInnerLoop(p, h);
  const double radius = lin.A.eigenvalues().cwiseAbs().maxCoeff();
  if (!(radius < 1.0))
    throw UserError(
        fmt::format("the arm's digital loop is unstable at initial_joint_rad: the spectral radius of its linearisation "
                    "is {} >= 1 (workspace_kp, workspace_kd, dob_cutoff_rad_per_sec, nominal_inertia_scale, "
                    "payload_kg, arm_period_sec = {})",
                    FormatDouble(radius), FormatDouble(h)));
}

ArmSimulator::ArmSimulator(const ArmParams& p, double arm_period_sec)
    : params_(p),
      h_(arm_period_sec),
      true_(ArmModel::True(p)),
      nominal_(ArmModel::Nominal(p)),
      lambda_(std::exp(-p.dob_cutoff_rad_per_sec * arm_period_sec)),
      kp_(p.workspace_kp[0], p.workspace_kp[1]),
      kd_(p.workspace_kd[0], p.workspace_kd[1]),
      tau_max_(p.torque_limit_nm[0], p.torque_limit_nm[1]) {
  CheckArmDesign(p, arm_period_sec);
  substeps_ = IntegratorSubsteps(p, arm_period_sec);
  const Reach reach = WellConditionedReach(p);
  r_min_m_ = reach.r_min_m;
  r_max_m_ = reach.r_max_m;
  joints_.q_rad = {p.initial_joint_rad[0], p.initial_joint_rad[1]};
  joints_.qd_rad_per_sec.setZero();
  // At rest before the first period: the "last period" had zero torque and zero acceleration.
  q_prev_ = joints_.q_rad;
  qd_prev_.setZero();
  tau_prev_.setZero();
  tau_dis_hat_.setZero();
  state_.q_rad = joints_.q_rad;
  state_.p_WC_m = ForwardKinematics(p, joints_.q_rad);
  J_ = Jacobian(p, joints_.q_rad);
  state_.theta_rad = joints_.q_rad.sum();
}

void ArmSimulator::Step(const Eigen::Vector2d& x_ref) {
  MRVS_CHECK(x_ref.allFinite(), "the workspace position command must be finite");
  const Eigen::Vector2d q = joints_.q_rad, qd = joints_.qd_rad_per_sec;

  // 1. DOB on the last period.
  const Eigen::Vector2d a_bar = (qd - qd_prev_) / h_;
  const double q2_mid = 0.5 * (q(1) + q_prev_(1));
  const Eigen::Vector2d qd_mid = 0.5 * (qd + qd_prev_);
  const Eigen::Vector2d d = tau_prev_ - nominal_.MassMatrix(q2_mid) * a_bar - nominal_.Bias(q2_mid, qd_mid);
  tau_dis_hat_ = lambda_ * tau_dis_hat_ + (1.0 - lambda_) * d;

  // 2. Workspace PD (x and J at q[k] were computed at the end of the last step), on the command
  // clamped into the well-conditioned reach.
  const Eigen::Matrix2d J = J_;
  const Eigen::Vector2d x = state_.p_WC_m;
  Eigen::Vector2d x_cmd = x_ref;
  const double r = x_ref.norm();
  const bool clamped = r > r_max_m_ || r < r_min_m_;
  if (clamped) {
    // Radially onto the annulus; a command at the base itself goes out along the current direction.
    const double rx = x.norm();
    const Eigen::Vector2d dir =
        r > 0.0 ? Eigen::Vector2d(x_ref / r) : (rx > 0.0 ? Eigen::Vector2d(x / rx) : Eigen::Vector2d(1.0, 0.0));
    x_cmd = dir * std::clamp(r, r_min_m_, r_max_m_);
  }
  const Eigen::Vector2d xd = J * qd;
  const Eigen::Vector2d a_ref = kp_.cwiseProduct(x_cmd - x) - kd_.cwiseProduct(xd);

  // 3. Joint acceleration command.
  const Eigen::Vector2d qdd_ref = JacobianInverse(params_, q, J) * (a_ref - JacobianDot(params_, q, qd) * qd);

  // 4. Torque, saturated per joint.
  Eigen::Vector2d tau = nominal_.MassMatrix(q(1)) * qdd_ref + nominal_.Bias(q(1), qd);
  if (params_.dob_enabled) tau += tau_dis_hat_;
  const double excess = std::max(std::fabs(tau(0)) / tau_max_(0), std::fabs(tau(1)) / tau_max_(1));
  const bool saturated = excess > 1.0;
  if (saturated) tau /= excess;  // keeps the direction of the torque, so of the acceleration
  const bool near_singular = Manipulability(q) < params_.min_manipulability;

  // 5. The arm over one period with the torque held.
  q_prev_ = q;
  qd_prev_ = qd;
  tau_prev_ = tau;
  IntegrateHeldTorque(true_, tau + tau_ext_nm_, h_, substeps_, &joints_);
  MRVS_CHECK(joints_.q_rad.allFinite() && joints_.qd_rad_per_sec.allFinite(),
             "the arm state became non-finite (a bounded torque over a finite period cannot do that)");

  ++steps_;
  saturated_steps_ += saturated;
  near_singular_steps_ += near_singular;
  clamped_steps_ += clamped;
  state_.t_sec = static_cast<double>(steps_) * h_;
  state_.q_rad = joints_.q_rad;
  state_.qd_rad_per_sec = joints_.qd_rad_per_sec;
  state_.tau_nm = tau;
  state_.tau_dist_hat_nm = tau_dis_hat_;
  state_.p_WC_m = ForwardKinematics(params_, joints_.q_rad);
  J_ = Jacobian(params_, joints_.q_rad);
  state_.v_WC_m_per_sec = J_ * joints_.qd_rad_per_sec;
  state_.theta_rad = joints_.q_rad.sum();
  state_.torque_saturated = saturated;
  state_.near_singular = near_singular;
  state_.command_clamped = clamped;
}

}  // namespace mrvs::arm
