#include "mrvs/control/design.h"

#include <cmath>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <fmt/core.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/control/linalg.h"
#include "mrvs/control/run_timing.h"
#include "mrvs/control/visual_axis.h"

namespace mrvs::control {

namespace {

// Below this ratio of extreme singular values a matrix that must be inverted is singular to working
// precision (double round-off is 1e-16; the lifted matrices carry a few digits less).
constexpr double kSingularRatio = 1e-12;

double SingularRatio(const MatrixXd& A) {
  if (A.size() == 0) return 1.0;
  Eigen::JacobiSVD<MatrixXd> svd(A);
  const auto& sv = svd.singularValues();
  return sv[0] > 0.0 ? sv[sv.size() - 1] / sv[0] : 0.0;
}

std::vector<double> ToZ(const std::vector<double>& s, double Ty) {
  std::vector<double> z;
  for (double v : s) z.push_back(std::exp(v * Ty));
  return z;
}

// The design's own inputs, given directly or derived from valid parameters: one line naming the field.
void CheckInputs(const DisturbanceModel& disturbance, const DesignOptions& options, double Ty) {
  ParamError e;
  if (!disturbance.IsValid(Ty, &e) || !DelayIsValid("delay_sec", options.delay_sec, Ty, &e))
    throw UserError(e.Message());
}

// Eq (22): F_d = -B~_p^{-1} A~_pd for M = N / n_p (B~_p square).
MatrixXd PerfectRejectionFd(const LiftedSystem& lifted, int np, int nd, const MultirateTiming& timing) {
  const int N = timing.N(), M = timing.M();
  if (M * np != N)
    throw UserError(
        fmt::format("multirate perfect rejection needs M = N / n: with N = {} inputs per frame and plant order n = {}, "
                    "M = {} state evaluation points make B~_p of eq (22) {} x {}, not square",
                    N, np, M, M * np, N));
  MatrixXd Bp(M * np, N), Apd(M * np, nd);
  for (int k = 0; k < M; ++k) {
    Bp.block(k * np, 0, np, N) = lifted.B_tilde[k].topRows(np);
    Apd.block(k * np, 0, np, nd) = lifted.A_tilde[k].block(0, np, np, nd);
  }
  if (SingularRatio(Bp) < kSingularRatio)
    throw UserError(fmt::format(
        "B~_p of eq (22) is singular for the timings mu = {}, nu = {}: perfect rejection cannot be designed",
        FormatList(timing.mu), FormatList(timing.nu)));
  return -Bp.fullPivLu().solve(Apd);
}

// The lifted observer-based controller with the pre/post slot split (see design.h).
LinearController BuildController(const LiftedSystem& lifted, const MatrixXd& F, const GopinathObserver& o,
                                 const std::vector<bool>& pre, const RowVectorXd& d_row) {
  const Eigen::Index N = F.rows(), n = F.cols(), m = o.order();
  Eigen::Index P = 0;
  for (bool b : pre) P += b ? 1 : 0;
  MatrixXd Ep = MatrixXd::Zero(N, P), Sq = MatrixXd::Zero(N, N);
  for (Eigen::Index j = 0, c = 0; j < N; ++j) {
    if (pre[j])
      Ep(j, c++) = 1.0;
    else
      Sq(j, j) = 1.0;
  }
  const Eigen::Index q = m + P;
  // x^ = X xi + d^ y, with X = [C^, 0].
  MatrixXd X = MatrixXd::Zero(n, q);
  X.leftCols(m) = o.C_hat;
  LinearController k;
  k.Cu.resize(N, q);
  k.Cu << Sq * F * o.C_hat, Ep;
  k.Du = Sq * F * o.d_hat;
  k.Ak.resize(q, q);
  k.Bk.resize(q);
  MatrixXd Av = MatrixXd::Zero(m, q);
  Av.leftCols(m) = o.A_hat;
  k.Ak.topRows(m) = Av + o.J_hat * k.Cu;
  k.Bk.head(m) = o.b_hat + o.J_hat * k.Du;
  if (P > 0) {
    const MatrixXd G = Ep.transpose() * F;  // p[i+1] = G x-[i+1], x-[i+1] = A x^[i] + B u[i]
    k.Ak.bottomRows(P) = G * (lifted.A * X + lifted.B * k.Cu);
    k.Bk.tail(P) = G * (lifted.A * o.d_hat + lifted.B * k.Du);
  }
  k.Co = Sq * k.Cu;
  k.Do = Sq * k.Du;
  if (P > 0) {
    k.Co += Ep * k.Ak.bottomRows(P);
    k.Do += Ep * k.Bk.tail(P);
  }
  k.Cp = lifted.C * (lifted.A * X + lifted.B * k.Cu);
  k.Dp = (lifted.C * (lifted.A * o.d_hat + lifted.B * k.Du))(0);
  k.Cd = d_row * X;
  k.Dd = d_row.dot(o.d_hat);
  return k;
}

// d = [0, c_cd] x: the modelled disturbance as a row on the augmented state.
RowVectorXd DisturbanceRow(int np, const DisturbanceModel& model) {
  RowVectorXd r = RowVectorXd::Zero(np + model.order());
  r.tail(model.order()) = model.c();
  return r;
}

GopinathObserver ObserverFor(const LiftedSystem& lifted, const std::vector<double>& poles_s, double Ty,
                             const char* field, const std::string& block) {
  const int n = static_cast<int>(lifted.A.rows());
  const std::vector<double> s = ExpandPoles(field, poles_s, n - 1, block);
  GopinathObserver o;
  if (!DesignGopinath(lifted.A, lifted.B, lifted.C, ToZ(s, Ty), &o))
    throw UserError(
        fmt::format("the {} cannot be placed: the lifted model of order {} is not observable from the sampled error "
                    "(a modelled harmonic aliases with another mode)",
                    block, n));
  return o;
}

// One Joseph-form measurement update of (x, P) by the scalar measurement h x + v, var(v) = r:
//   K = P h^T / (h P h^T + r),  P <- (I - K h) P (I - K h)^T + r K K^T.
// Returns I - K h (for the estimate's linear map) and writes K.
MatrixXd JosephUpdate(const RowVectorXd& h, double r, MatrixXd* P, VectorXd* K) {
  const VectorXd Ph = *P * h.transpose();
  *K = Ph / (h.dot(Ph) + r);
  MatrixXd IKH = -*K * h;
  IKH.diagonal().array() += 1.0;
  const MatrixXd next = IKH * *P * IKH.transpose() + r * *K * K->transpose();
  *P = 0.5 * (next + next.transpose());
  return IKH;
}

// The Kalman estimator of the full model (see KalmanEstimatorDesign): prior, the covariance and the
// linear map of the latched estimate, the observability residual.
void DesignKalman(FeedforwardDesign* f) {
  const LiftedSystem& L = f->full_lifted;
  const ContinuousSystem& plant = f->c2.plant;
  const DisturbanceModel& dist = f->full_disturbance;
  const int n = static_cast<int>(L.A.rows()), np = plant.order();
  KalmanEstimatorDesign& k = f->kalman;
  // State scales D: position-like states 1, derivative states the block's natural frequency.
  VectorXd D = VectorXd::Ones(n);
  const double det = std::fabs(plant.A.determinant());
  const double wp = det > 0.0 ? std::pow(det, 1.0 / np) : 1.0;
  for (int r = 1; r < np; ++r) D[r] = std::pow(wp, r);
  const double w0 = 2.0 * M_PI / dist.base_period_sec;
  for (size_t h = 0; h < dist.harmonics.size(); ++h)
    D[np + dist.HarmonicOffset(static_cast<int>(h)) + 1] = dist.harmonics[h] * w0;
  const double s0 = KalmanEstimatorDesign::kPriorStdM, r = k.measurement_variance;
  k.P0 = (s0 * D).array().square().matrix().asDiagonal();
  bool has_pre = false;
  for (bool b : f->c2.pre_slot) has_pre |= b;
  // Frames before the latch (as the controller runs): y[0..i_s] without delay; with delay the latch
  // is the prediction made at frame i_s - 1 (and at the first frame when i_s <= 1).
  k.measurements = has_pre ? std::max(f->switch_frame, 1) : f->switch_frame + 1;
  // The design recursions stop after kMaxDesignFrames frames (a later latch only adds information).
  const int m = std::min(k.measurements, KalmanEstimatorDesign::kMaxDesignFrames);
  // The filter as the controller runs it. Its error is Phi (prior error) + (noise part); the Joseph-form P
  // is the exact covariance of both for any gain, so the noise part's covariance is P - Phi P0 Phi^T.
  MatrixXd P = k.P0, Phi = MatrixXd::Identity(n, n);
  VectorXd K;
  for (int j = 0; j < m; ++j) {
    Phi = JosephUpdate(L.C, r, &P, &K) * Phi;
    if (j + 1 < m || has_pre) {
      P = L.A * P * L.A.transpose();
      Phi = L.A * Phi;
    }
  }
  k.P_switch = 0.5 * (P + P.transpose());
  const int nh = static_cast<int>(f->F_dh.cols());
  const MatrixXd noise_cov = k.P_switch - Phi * k.P0 * Phi.transpose();
  const MatrixXd Fh = f->F_dh;
  const double noise2 =
      (Fh * noise_cov.block(f->harmonic_offset, f->harmonic_offset, nh, nh) * Fh.transpose()).trace() / r;
  f->estimator_noise_gain = std::sqrt(std::max(noise2, 0.0));
  // Recursive least squares of the initial state from the same frames, rows C A^j: the prior error
  // reaches the estimate through P_0|s P0^{-1}.
  MatrixXd Q = k.P0;
  RowVectorXd h = L.C;
  for (int j = 0; j < m; ++j) {
    JosephUpdate(h, r, &Q, &K);
    h = h * L.A;
  }
  const VectorXd Dinv = D.cwiseInverse();
  f->estimator_residual = SpectralNorm(Dinv.asDiagonal() * Q * Dinv.asDiagonal()) / (s0 * s0);
  // The residuals with three significant digits ({:.3g}): results, not values a user types back.
  if (!(f->estimator_residual <= FeedforwardDesign::kMaxEstimatorResidual))
    throw UserError(
        fmt::format("switch_time_sec = {} is too early: the disturbance estimate latched at frame {} is not converged, "
                    "the {} states of the full model are not observable from the {} frames before it "
                    "(prior error left {:.3g} > {:.3g}); use a later switch time",
                    FormatDouble(f->switch_time_sec), f->switch_frame, n, m, f->estimator_residual,
                    FeedforwardDesign::kMaxEstimatorResidual));
}

}  // namespace

std::vector<double> ExpandPoles(const char* field, const std::vector<double>& poles, int count,
                                const std::string& block) {
  ParamError e;
  if (!PolesAreValid(field, poles, &e)) throw UserError(e.Message());
  if (poles.size() == 1) return std::vector<double>(count, poles[0]);
  if (static_cast<int>(poles.size()) != count)
    throw UserError(fmt::format("{} = {} lists {} poles, but the {} has {} (or give one value for all)", field,
                                FormatList(poles), poles.size(), block, count));
  return poles;
}

std::vector<bool> PreSlots(const MultirateTiming& timing, double delay_sec) {
  std::vector<bool> pre;
  // Slot j starts at mu_{j-1} Ty; the 1e-12 Ty margin keeps a start that equals Td (in decimal
  // seconds, up to round-off) a post slot.
  for (int j = 0; j < timing.N(); ++j)
    pre.push_back(timing.mu[j] * timing.output_period_sec < delay_sec - 1e-12 * timing.output_period_sec);
  return pre;
}

ObserverFeedbackDesign DesignMultirate(const ContinuousSystem& plant, const DisturbanceModel& disturbance,
                                       const MultirateTiming& timing, const DesignOptions& options) {
  timing.Validate();
  const double Ty = timing.output_period_sec;
  CheckInputs(disturbance, options, Ty);
  ObserverFeedbackDesign d;
  d.name = ControllerTypeName(disturbance.harmonics.empty() ? ControllerType::kMultirate
                                                            : ControllerType::kMultirateFeedbackRepetitive);
  d.plant = plant;
  d.disturbance = disturbance;
  d.augmented = Augment(plant, disturbance);
  d.timing = timing;
  d.lifted = Lift(d.augmented, timing);
  d.delay_sec = options.delay_sec;
  const int np = d.np(), nd = d.nd();
  d.F_d = PerfectRejectionFd(d.lifted, np, nd, timing);

  // F_p: the continuous design K_c, sampled exactly, reached by the least-norm lifted gain.
  const std::vector<double> s =
      ExpandPoles("regulator_poles_rad_per_sec", options.regulator_poles_rad_per_sec, np, "regulator");
  RowVectorXd Kc;
  if (!PlaceSingleInput(plant.A, plant.b, s, &Kc))
    throw UserError("the regulator cannot be placed: the plant is not controllable");
  const MatrixXd Phi = ((plant.A - plant.b * Kc) * Ty).exp();
  const MatrixXd Ap = d.lifted.A.topLeftCorner(np, np);
  const MatrixXd Bp = d.lifted.B.topRows(np);
  const MatrixXd BBt = Bp * Bp.transpose();
  if (SingularRatio(BBt) < kSingularRatio)
    throw UserError("the regulator cannot be placed: the lifted input matrix B_p does not have full row rank");
  d.F_p = Bp.transpose() * BBt.ldlt().solve(Phi - Ap);
  d.regulator_poles_z = ToZ(s, Ty);

  d.F.resize(timing.N(), np + nd);
  d.F << d.F_p, d.F_d;
  d.observer = ObserverFor(d.lifted, options.observer_poles_rad_per_sec, Ty, "observer_poles_rad_per_sec",
                           "reduced-order observer");
  d.pre_slot = PreSlots(timing, options.delay_sec);
  d.controller = BuildController(d.lifted, d.F, d.observer, d.pre_slot, DisturbanceRow(np, disturbance));
  return d;
}

ObserverFeedbackDesign DesignSingleRate(const ContinuousSystem& plant, const DisturbanceModel& disturbance,
                                        double output_period_sec, const DesignOptions& options) {
  const double Ty = output_period_sec;
  const MultirateTiming timing = MultirateTiming::SingleRate(Ty);
  CheckInputs(disturbance, options, Ty);
  ObserverFeedbackDesign d;
  d.name = ControllerTypeName(ControllerType::kSingleRate);
  d.single_rate = true;
  d.plant = plant;
  d.disturbance = disturbance;
  d.augmented = Augment(plant, disturbance);
  d.timing = timing;
  d.lifted = Lift(d.augmented, timing);
  d.delay_sec = options.delay_sec;
  const int np = d.np(), nd = d.nd();
  const MatrixXd Ap = d.lifted.A.topLeftCorner(np, np);
  const MatrixXd Apd = d.lifted.A.topRightCorner(np, nd);
  const MatrixXd Ad = d.lifted.A.bottomRightCorner(nd, nd);
  const VectorXd bp = d.lifted.B.topRows(np).col(0);
  const RowVectorXd cp = plant.c;

  const std::vector<double> s =
      ExpandPoles("regulator_poles_rad_per_sec", options.regulator_poles_rad_per_sec, np, "regulator");
  d.regulator_poles_z = ToZ(s, Ty);
  RowVectorXd K;
  if (!PlaceSingleInput(Ap, bp, d.regulator_poles_z, &K))
    throw UserError("the regulator cannot be placed: the sampled plant is not controllable");
  d.F_p = -K;

  // Output regulation: unknowns vec(Pi) (column-major, np nd values) and Gamma (nd values).
  //   Pi A_d - A_p Pi - b_p Gamma = A_pd   (np nd equations)
  //   c_p Pi = 0                            (nd equations)
  const int nu = np * nd + nd;
  MatrixXd E = MatrixXd::Zero(nu, nu);
  VectorXd rhs = VectorXd::Zero(nu);
  for (int col = 0; col < nd; ++col) {
    // column `col` of Pi A_d = sum_l Pi(:, l) A_d(l, col)
    for (int l = 0; l < nd; ++l) E.block(col * np, l * np, np, np) += Ad(l, col) * MatrixXd::Identity(np, np);
    E.block(col * np, col * np, np, np) -= Ap;
    E.block(col * np, np * nd + col, np, 1) = -bp;
    rhs.segment(col * np, np) = Apd.col(col);
    E.block(np * nd + col, col * np, 1, np) = cp;
  }
  d.Pi = MatrixXd::Zero(np, nd);
  d.Gamma = RowVectorXd::Zero(nd);
  if (nd > 0) {
    if (SingularRatio(E) < kSingularRatio)
      throw UserError(
          "the single-rate regulator equations have no solution: a modelled harmonic coincides "
          "with a zero of the sampled plant");
    const VectorXd sol = E.fullPivLu().solve(rhs);
    for (int col = 0; col < nd; ++col) d.Pi.col(col) = sol.segment(col * np, np);
    d.Gamma = sol.tail(nd).transpose();
  }
  d.F_d = d.Gamma - d.F_p * d.Pi;
  d.F.resize(1, np + nd);
  d.F << d.F_p, d.F_d;
  d.observer = ObserverFor(d.lifted, options.observer_poles_rad_per_sec, Ty, "observer_poles_rad_per_sec",
                           "reduced-order observer");
  d.pre_slot = PreSlots(timing, options.delay_sec);
  d.controller = BuildController(d.lifted, d.F, d.observer, d.pre_slot, DisturbanceRow(np, disturbance));
  return d;
}

FeedforwardDesign DesignFeedforward(const ContinuousSystem& plant, const DisturbanceModel& disturbance,
                                    const MultirateTiming& timing, const DesignOptions& options,
                                    const std::vector<double>& estimator_poles, double switch_time_sec,
                                    EstimatorKind estimator_kind) {
  if (disturbance.harmonics.empty())
    throw UserError("harmonics = [] must list at least one order for a repetitive controller");
  ParamError e;
  if (!SwitchTimeIsValid(switch_time_sec, &e)) throw UserError(e.Message());
  const double Ty = timing.output_period_sec;
  FeedforwardDesign f;
  DisturbanceModel c2_model = disturbance;
  c2_model.harmonics.clear();
  f.c2 = DesignMultirate(plant, c2_model, timing, options);
  f.c2.name = "c2";
  CheckInputs(disturbance, options, Ty);
  f.full_disturbance = disturbance;
  f.full_augmented = Augment(plant, disturbance);
  f.full_lifted = Lift(f.full_augmented, timing);
  const int np = plant.order(), nd = disturbance.order();
  f.F_d_full = PerfectRejectionFd(f.full_lifted, np, nd, timing);
  f.harmonic_offset = np + disturbance.HarmonicOffset(0);
  const int nh = 2 * static_cast<int>(disturbance.harmonics.size());
  f.F_dh = f.F_d_full.rightCols(nh);
  f.A_dd = f.full_lifted.A.block(f.harmonic_offset, f.harmonic_offset, nh, nh);
  f.estimator_poles_rad_per_sec = estimator_poles;
  f.estimator = ObserverFor(f.full_lifted, estimator_poles, Ty, "estimator_poles_rad_per_sec", "disturbance estimator");
  f.switch_time_sec = switch_time_sec;
  f.switch_frame = SwitchFrame(switch_time_sec, Ty);
  f.switch_instant_sec = SwitchInstantSec(switch_time_sec, Ty);
  f.estimator_kind = estimator_kind;
  if (estimator_kind == EstimatorKind::kKalman) {
    DesignKalman(&f);
    return f;
  }
  const int updates = f.switch_frame - (options.delay_sec > 0.0 ? 1 : 0);
  f.estimator_residual = 1.0;
  if (updates >= 0) {
    const GopinathObserver& e = f.estimator;
    MatrixXd power = MatrixXd::Identity(e.order(), e.order());
    double noise2 = (f.F_dh * e.d_hat.segment(f.harmonic_offset, nh)).squaredNorm();
    for (int i = 0; i < updates; ++i) {
      noise2 += (f.F_dh * (e.C_hat * power * e.b_hat).segment(f.harmonic_offset, nh)).squaredNorm();
      power = e.A_hat * power;
    }
    f.estimator_residual = SpectralNorm(power);
    f.estimator_noise_gain = std::sqrt(noise2);
  }
  if (!(f.estimator_residual <= FeedforwardDesign::kMaxEstimatorResidual))
    throw UserError(
        fmt::format("estimator_poles_rad_per_sec = {} leave the disturbance estimator unconverged at the switch "
                    "(t0 = {} s, frame {}): ||A^^k|| = {:.3g} > {:.3g} after k = {} updates; use faster poles or a "
                    "later switch_time_sec",
                    FormatList(estimator_poles), FormatDouble(switch_time_sec), f.switch_frame, f.estimator_residual,
                    FeedforwardDesign::kMaxEstimatorResidual, std::max(updates, 0)));
  return f;
}

ControllerDesign DesignController(const PlantParams& plant_params, const TimingParams& timing_params,
                                  const ControllerParams& c) {
  ParamError e;
  if (!plant_params.IsValid(&e) || !timing_params.IsValid(&e) || !timing_params.IsValidFor(c.type, &e) ||
      !c.IsValid(&e) || !c.IsValidFor(timing_params, &e))
    throw UserError(e.Message());
  const ContinuousSystem plant = AxisErrorSystem(plant_params);
  DesignOptions options;
  options.regulator_poles_rad_per_sec = c.regulator_poles_rad_per_sec;
  options.observer_poles_rad_per_sec = c.observer_poles_rad_per_sec;
  options.delay_sec = timing_params.measurement_delay_sec;
  DisturbanceModel model;
  model.constant = c.include_constant;
  model.harmonics = c.harmonics;
  model.base_period_sec = c.base_period_sec;
  ControllerDesign d;
  d.type = c.type;
  switch (c.type) {
    case ControllerType::kSingleRate:
      d.feedback = DesignSingleRate(plant, model, timing_params.output_period_sec, options);
      break;
    case ControllerType::kMultirate:
      model.harmonics.clear();
      d.feedback = DesignMultirate(plant, model, MultirateTiming::FromParams(timing_params, plant.order()), options);
      break;
    case ControllerType::kMultirateFeedbackRepetitive:
      d.feedback = DesignMultirate(plant, model, MultirateTiming::FromParams(timing_params, plant.order()), options);
      break;
    case ControllerType::kMultirateFeedforwardRepetitive:
      d.feedforward = DesignFeedforward(plant, model, MultirateTiming::FromParams(timing_params, plant.order()),
                                        options, c.estimator_poles_rad_per_sec, c.switch_time_sec);
      break;
  }
  return d;
}

const char* EstimatorKindName(EstimatorKind kind) { return kind == EstimatorKind::kKalman ? "kalman" : "gopinath"; }

}  // namespace mrvs::control
