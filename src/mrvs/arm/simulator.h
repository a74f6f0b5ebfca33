#pragma once
// The arm of Fig. 5 driven by the workspace position controller of Fig. 6 with a joint-space disturbance
// observer (DOB): one digital loop at period h = arm_period_sec (1 ms), the torque held in between.
//
// Input, every period k:  x_ref[k] = p_WC^ref [m], the workspace position command (from the visual loop).
// Measured at t_k = k h:  q[k], q'[k] (joint encoders).
// Controller state:       q[k-1], q'[k-1], tau[k-1] (the torque applied over the last period), tau_dis_hat.
// Nominal model (model.h, ArmModel::Nominal): M_n(q), c_n(q, q').
//
// 1. DOB, per joint, on the nominal model M_n q'' + c_n = tau - tau_dis (the paper's u - d, eq 8), with
//    a first-order low-pass of cutoff g (lambda = exp(-g h), the exact discretisation for a held input):
//      a_bar    = (q'[k] - q'[k-1]) / h                              mean acceleration of the last period
//      d[k]     = tau[k-1] - M_n(q_mid) a_bar - c_n(q_mid, q'_mid)   mid-period q and q'
//      tau_dis_hat[k] = lambda tau_dis_hat[k-1] + (1 - lambda) d[k]
// 2. Workspace PD of Fig. 6 on x = p_WC(q[k]), x' = J(q[k]) q'[k]:
//      a_ref = Kp (x_ref[k] - x) - Kd x'
//    x_ref is first clamped radially into the well-conditioned reach r_min <= |x_ref| <= r_max (the
//    annulus where |sin q2| >= min_manipulability, as the scenario's reach check), so a command out of
//    reach gives a flagged, bounded motion towards the nearest reachable point.
// 3. Joint acceleration command (exact linearisation of a_WC = J q'' + J' q'):
//      q''_ref = J^-1 (a_ref - J' q'),  J^-1 replaced by damped least squares when |sin q2| is small
// 4. Torque: tau[k] = sat(M_n(q) q''_ref + c_n(q, q') + tau_dis_hat[k]) (the DOB term only when
//    dob_enabled; the estimate is kept up to date either way, for the log). sat scales the whole vector
//    down until |tau_i| <= torque_limit_nm[i] for both joints, keeping its direction.
// 5. Arm: M q'' + c + f = tau[k] + tau_ext integrated over [t_k, t_k + h) (integrator.h).
//
// In the nominal case (nominal_inertia_scale = 1, no payload, no friction) steps 3-4 make each workspace
// axis a double integrator driven by a_ref held over h, and the loop is exactly the sampled model of
// inner_loop_model.h; the DOB removes what the nominal model gets wrong. No allocation in Step().
#include <cstdint>

#include <Eigen/Core>

#include "mrvs/arm/integrator.h"
#include "mrvs/arm/model.h"
#include "mrvs/arm/params.h"

namespace mrvs::arm {

struct ArmState {
  double t_sec = 0.0;
  Eigen::Vector2d q_rad = Eigen::Vector2d::Zero();
  Eigen::Vector2d qd_rad_per_sec = Eigen::Vector2d::Zero();
  Eigen::Vector2d tau_nm = Eigen::Vector2d::Zero();           // applied over the last period (after saturation)
  Eigen::Vector2d tau_dist_hat_nm = Eigen::Vector2d::Zero();  // DOB estimate used in the last period
  Eigen::Vector2d p_WC_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d v_WC_m_per_sec = Eigen::Vector2d::Zero();
  double theta_rad = 0.0;         // q1 + q2 (eq 27)
  bool torque_saturated = false;  // the last step's torque hit a limit
  bool near_singular = false;     // the last step ran with |sin q2| < min_manipulability
  bool command_clamped = false;   // the last step's command lay outside the well-conditioned reach
};

/// Checks that a parameter set gives a sound 1 ms loop: valid parameters (ArmParams::IsValid) and a
/// positive period, friction that the integrator can take in at most kMaxIntegratorSubsteps, and a
/// linearised digital loop (inner_loop_model.h) stable at the initial pose. UserError with one line naming
/// the fields otherwise.
void CheckArmDesign(const ArmParams& p, double arm_period_sec);

/// RK4 steps per arm period: integrator_substeps, raised where the friction needs more so that
/// (h / n) * (fastest friction rate) <= 0.5 (the stiff part of smoothed Coulomb friction).
int IntegratorSubsteps(const ArmParams& p, double arm_period_sec);

class ArmSimulator {
 public:
  /// Starts at rest at p.initial_joint_rad with zero torque. Runs CheckArmDesign (UserError).
  ArmSimulator(const ArmParams& p, double arm_period_sec);

  /// One arm period with this workspace command.
  void Step(const Eigen::Vector2d& x_ref_W_m);
  const ArmState& state() const { return state_; }

  /// External joint torque acting on the arm (a disturbance the controller does not know), held until
  /// changed; it adds to the motor torque in the dynamics.
  void SetExternalTorque(const Eigen::Vector2d& tau_ext_nm) { tau_ext_nm_ = tau_ext_nm; }

  // Counters for the run summary.
  int64_t steps() const { return steps_; }
  int64_t saturated_steps() const { return saturated_steps_; }
  int64_t near_singular_steps() const { return near_singular_steps_; }
  int64_t clamped_steps() const { return clamped_steps_; }
  int substeps() const { return substeps_; }

  const ArmParams& params() const { return params_; }
  double period_sec() const { return h_; }
  const ArmModel& true_model() const { return true_; }
  const ArmModel& nominal_model() const { return nominal_; }

 private:
  ArmParams params_;
  double h_;
  ArmModel true_, nominal_;
  double lambda_;  // exp(-g h)
  Eigen::Vector2d kp_, kd_, tau_max_;
  int substeps_;
  double r_min_m_, r_max_m_;  // well-conditioned reach

  JointState joints_;
  Eigen::Vector2d q_prev_, qd_prev_, tau_prev_, tau_dis_hat_;
  Eigen::Vector2d tau_ext_nm_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d J_;  // J(q[k]), kept from the end of the last step
  ArmState state_;
  int64_t steps_ = 0, saturated_steps_ = 0, near_singular_steps_ = 0, clamped_steps_ = 0;
};

/// The inverse of J used in step 3 at q: the exact inverse while |sin q2| >= w_th, otherwise damped least
/// squares J^T (J J^T + l^2 I)^-1 with l^2 = (1 - (|sin q2| / w_th)^2) s_th^2, where
/// w_th = max(min_manipulability, 1e-3) and s_th = l1 l2 w_th / (l1 + l2) (about the smallest singular
/// value of J at the threshold). Bounded everywhere, continuous at the threshold.
Eigen::Matrix2d JacobianInverse(const ArmParams& p, const Eigen::Vector2d& q_rad, const Eigen::Matrix2d& J);

}  // namespace mrvs::arm
