#pragma once
// Perfect disturbance rejection design (paper Sec. 2.2, Sec. 3) and the single-rate baseline.
//
// Every controller here is an observer-based state feedback on the lifted augmented plant (12)-(13):
//   u[i] = F_p x^_p[i] + F_d x^_d[i] = F x^[i]                                              (17)
// with the Gopinath observer (15)-(16) on the sampling points. The pieces:
//
//  F_d, multirate, eq (22):  F_d = -B~_p^{-1} A~_pd, with B~_p (M n_p x N) square, i.e. M = N / n_p.
//    It zeroes the effect of x_d[i] on x_p at every t = (i + nu_k) Ty (19)-(20).
//  F_d, single rate (N = M = 1), output regulation: Pi (n_p x n_d) and Gamma (1 x n_d) solve
//      Pi A_d = A_p Pi + A_pd + b_p Gamma,   c_p Pi = 0,
//    and F_d = Gamma - F_p Pi: in steady state x_p[i] = Pi x_d[i], so y = 0 at every t = i Ty.
//  F_p, the pole-placement rule (poles s given in rad/s, placed at z = e^{s Ty}):
//    multirate: K_c places eig(A_cp - b_cp K_c) = s (continuous Ackermann), Phi = e^{(A_cp - b_cp K_c) Ty},
//      and F_p = B_p^+ (Phi - A_p) is the least-norm gain with A_p + B_p F_p = Phi exactly: at the
//      sampling points the regulated plant moves as the continuous design would.
//    single rate: F_p = -K with eig(A_p - b_p K) = e^{s Ty} (discrete Ackermann).
//  Observer poles: eig(A^) = e^{s Ty}.
//
// Measurement delay Td in [0, Ty]: the image taken at i Ty is usable from i Ty + Td. Input slot j is
// "pre" when it starts before that (mu_{j-1} Ty < Td): its value is decided one frame ahead, from the
// exact one-step prediction x-[i+1] = A x^[i] + B u[i]; the other ("post") slots use x^[i] itself.
// Both estimates converge to x (their errors are A C^ e_v and C^ e_v), so in steady state u = F x
// exactly as without delay. Td = 0 has no pre slot and the controller is eq (23).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mrvs/control/disturbance.h"
#include "mrvs/control/lifting.h"
#include "mrvs/control/observer.h"
#include "mrvs/control/params.h"

namespace mrvs::control {

/// The designed controller as one lifted linear system, stepped once per Ty when y[i] is available:
///   xi[i+1] = Ak xi[i] + Bk y[i]
///   u[i]    = Cu xi[i] + Du y[i]    the N inputs applied during frame i
///   out[i]  = Co xi[i] + Do y[i]    what is decided at step i: post slots of frame i, pre slots of frame i+1
/// State xi = [v^ (observer, n-1); p (the P pre-slot values of the current frame)]. With Td = 0,
/// xi = v^, u = out and (Ak, Bk, Cu, Du) is eq (23):
///   Ak = A^ + J^ F C^,  Bk = b^ + J^ F d^,  Cu = F C^,  Du = F d^.
/// Two monitor outputs ride along: the prediction of the next measurement (used in place of a missing
/// one) and the estimated disturbance d^ = c_cd x^_d[i]:
///   y-[i+1] = Cp xi[i] + Dp y[i] = C (A x^[i] + B u[i]),   d^[i] = Cd xi[i] + Dd y[i].
struct LinearController {
  Eigen::MatrixXd Ak;
  Eigen::VectorXd Bk;
  Eigen::MatrixXd Cu;
  Eigen::VectorXd Du;
  Eigen::MatrixXd Co;
  Eigen::VectorXd Do;
  Eigen::RowVectorXd Cp;
  double Dp = 0.0;
  Eigen::RowVectorXd Cd;
  double Dd = 0.0;
  int order() const { return static_cast<int>(Ak.rows()); }
};

/// Requested poles of the design blocks, continuous-time values s [rad/s] (one value: every pole of
/// the block there; otherwise one value per pole), and the measurement delay.
struct DesignOptions {
  std::vector<double> regulator_poles_rad_per_sec = {-20.0};
  std::vector<double> observer_poles_rad_per_sec = {-40.0};
  double delay_sec = 0.0;
};

/// Multirate (single rate when N = 1) observer-based perfect-rejection controller.
struct ObserverFeedbackDesign {
  std::string name;  // "multirate", "multirate_feedback_repetitive", "single_rate", "c2"
  bool single_rate = false;
  ContinuousSystem plant;        // the plant of (8)-(9) (n_p states)
  DisturbanceModel disturbance;  // (10)
  ContinuousSystem augmented;    // (12)-(13)
  MultirateTiming timing;
  LiftedSystem lifted;  // (4)-(7) of the augmented system
  double delay_sec = 0.0;
  std::vector<bool> pre_slot;  // N flags: slot j starts before the measurement of its frame arrives
  Eigen::MatrixXd F_p;         // N x n_p
  Eigen::MatrixXd F_d;         // N x n_d
  Eigen::MatrixXd F;           // [F_p, F_d]
  Eigen::MatrixXd Pi;          // single rate only: steady-state x_p = Pi x_d
  Eigen::RowVectorXd Gamma;    // single rate only: steady-state u = Gamma x_d
  std::vector<double> regulator_poles_z;
  GopinathObserver observer;
  LinearController controller;

  int np() const { return plant.order(); }
  int nd() const { return disturbance.order(); }
  int n() const { return augmented.order(); }
  int N() const { return timing.N(); }
};

/// The open-loop disturbance estimator of the feedforward controller.
///  kKalman (the default): the minimum-variance estimate of the full state [x_p; x_d] from the frames
///    before the switch, a time-varying Kalman filter on the lifted model with no process noise (the
///    disturbance model is exact), i.e. recursive least squares of the initial state. Joseph-form updates.
///  kGopinath: the reduced-order observer (15)-(16) of the full model with its own poles
///    (estimator_poles_rad_per_sec), which must have converged by the switch.
enum class EstimatorKind { kKalman, kGopinath };
/// "kalman", "gopinath" (design.json's estimator_kind).
const char* EstimatorKindName(EstimatorKind kind);

/// The Kalman estimator's data. Prior x^[0|-1] = 0 with covariance P0 = (s0 D)^2, D = diag of the state
/// scales: 1 for every position-like state (e, the constant, each harmonic's d_k), the block's natural
/// frequency for the derivative states (sqrt(kp) for e', k w0 for d_k'), so that each state's prior
/// spread corresponds to s0 = kPriorStdM of position. Measurement variance r = kMeasurementStdM^2.
/// The estimate depends on P0 / r only, and for P0 >> r not even on that (tested: P0 scaled by 1e-4 and
/// 1e4 changes the noisy steady-state error by < 1e-2 relative); r is of the order of the image noise.
struct KalmanEstimatorDesign {
  static constexpr double kPriorStdM = 1.0;         // far above any target offset or motion amplitude
  static constexpr double kMeasurementStdM = 1e-5;  // sub-pixel feature noise, ~10 um
  /// The design's covariance recursions (P_switch, the noise gain, the residual) stop after this many
  /// frames; a later switch only adds information (the residual can only shrink).
  static constexpr int kMaxDesignFrames = 10000;
  Eigen::MatrixXd P0;  // n x n, diagonal
  double measurement_variance = kMeasurementStdM * kMeasurementStdM;
  int measurements = 0;      // frames used before the latch (i_s + 1, or i_s with delay)
  Eigen::MatrixXd P_switch;  // covariance of the latched estimate (the filter's, without missing frames)
};

/// Feedforward repetitive controller (Sec. 3.2, Fig. 4).
///  - C2: the `multirate` design (constant disturbance only), fed with the measurement and its own output;
///  - an estimator of the full model (plant + constant + harmonics; EstimatorKind), driven by the
///    measurement and the total input, never fed back before the switch;
///  - the switch: at frame i_s (the first sampling instant at or after t0) the harmonic part x^_dh of
///    the estimate is latched, then propagated open loop, x^_dh[i+1] = A_dd x^_dh[i] (25), and
///    u_ff = F_dh x^_dh (the harmonic columns of eq (22)) is added to C2's output;
///  - C2 at the switch: its observer state is set so that its estimate of [x_p; x_dc] equals the
///    estimator's. From then on the disturbance left for C2 is exactly the constant one it models, so
///    C2 continues from a consistent state and the switch causes no bump beyond the estimation error.
struct FeedforwardDesign {
  ObserverFeedbackDesign c2;
  DisturbanceModel full_disturbance;
  ContinuousSystem full_augmented;
  LiftedSystem full_lifted;
  Eigen::MatrixXd F_d_full;  // N x n_d, eq (22) on the full model (its constant column is C2's F_d)
  Eigen::MatrixXd F_dh;      // N x (2 * harmonics)
  Eigen::MatrixXd A_dd;      // e^{A_cd,h Ty}, eq (25)
  int harmonic_offset = 0;   // index of the first harmonic state in the full state [x_p; x_d]
  EstimatorKind estimator_kind = EstimatorKind::kKalman;
  KalmanEstimatorDesign kalman;  // kKalman
  /// kGopinath's observer; designed (and its poles checked) for either kind, used only by kGopinath.
  GopinathObserver estimator;
  std::vector<double> estimator_poles_rad_per_sec;
  double switch_time_sec = 0.5;   // t0
  int switch_frame = 0;           // i_s
  double switch_instant_sec = 0;  // i_s Ty
  /// The fraction of the estimator's initial error still present in the latched estimate; at most
  /// kMaxEstimatorResidual.
  ///  kKalman: ||D^-1 P_0|s D^-1|| / s0^2 = ||P0^{-1/2} P_0|s P0^{-1/2}||, P_0|s the posterior covariance of the
  ///    initial state given the k frames before the latch: the prior error enters the estimate through
  ///    P_0|s P0^{-1} (well below the limit exactly when [x_p; x_d] is observable from those frames; a
  ///    direction they do not see keeps ~1).
  ///  kGopinath: ||A^_e^k||_2 with k the estimator updates before the latch (k = i_s, or i_s - 1 with delay).
  double estimator_residual = 1.0;
  static constexpr double kMaxEstimatorResidual = 1e-3;
  /// RMS of the latched feedforward u_ff (over its N slots, root of the sum of squares) per unit RMS of
  /// white measurement noise: ||F_dh S_h G||_F, G the map from the measurements before the latch to the
  /// latched estimate and S_h the harmonic rows. Gopinath: G from (15)-(16), the price of fast poles;
  /// Kalman: the least-squares map (r ||F_dh S_h G||_F^2 = trace(F_dh P_hh F_dh^T) up to the prior's share).
  double estimator_noise_gain = 0.0;
};

/// Multirate design: F_d of eq (22), F_p by the rule above, Gopinath observer. Throws UserError for an
/// invalid disturbance model (DisturbanceModel::IsValid) or delay, when M != N / n_p, when B~_p is
/// singular, for bad poles or an unobservable model; each one line naming the field.
ObserverFeedbackDesign DesignMultirate(const ContinuousSystem& plant, const DisturbanceModel& disturbance,
                                       const MultirateTiming& timing, const DesignOptions& options);

/// Single-rate baseline (N = M = 1): output regulation, discrete Ackermann, Gopinath observer.
ObserverFeedbackDesign DesignSingleRate(const ContinuousSystem& plant, const DisturbanceModel& disturbance,
                                        double output_period_sec, const DesignOptions& options);

/// Feedforward repetitive design; `disturbance` is the full model (constant and harmonics). Throws
/// UserError (naming switch_time_sec) when the estimate is not converged at the switch.
FeedforwardDesign DesignFeedforward(const ContinuousSystem& plant, const DisturbanceModel& disturbance,
                                    const MultirateTiming& timing, const DesignOptions& options,
                                    const std::vector<double>& estimator_poles_rad_per_sec, double switch_time_sec,
                                    EstimatorKind estimator_kind = EstimatorKind::kKalman);

/// The design of any controller type of the scenario, for one workspace axis (eq (26) mapped by
/// visual_axis.h). Exactly one of the two members is set.
struct ControllerDesign {
  ControllerType type = ControllerType::kMultirate;
  std::optional<ObserverFeedbackDesign> feedback;  // single_rate, multirate, multirate_feedback_repetitive
  std::optional<FeedforwardDesign> feedforward;    // multirate_feedforward_repetitive
};

/// Refuses invalid parameters first (their IsValid and IsValidFor: UserError with the first broken rule,
/// naming the struct's field), then designs; the design's own failures are UserErrors too.
ControllerDesign DesignController(const PlantParams& plant, const TimingParams& timing,
                                  const ControllerParams& controller);

/// Expands a pole request to `count` values: one value repeated, or exactly `count` values; each must be
/// finite and negative (PolesAreValid). Throws UserError naming `field` otherwise.
std::vector<double> ExpandPoles(const char* field, const std::vector<double>& poles_rad_per_sec, int count,
                                const std::string& block);

/// The pre/post split of the N input slots for a delay (see above).
std::vector<bool> PreSlots(const MultirateTiming& timing, double delay_sec);

}  // namespace mrvs::control
