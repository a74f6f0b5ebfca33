#include "mrvs/control/controller.h"

#include <utility>

#include "mrvs/common/error.h"

namespace mrvs::control {

Controller::Controller(std::string name, MultirateTiming timing, std::vector<bool> pre)
    : name_(std::move(name)), timing_(std::move(timing)), pre_(std::move(pre)) {
  const int N = timing_.N();
  MRVS_CHECK(static_cast<int>(pre_.size()) == N, "Controller: one pre flag per slot");
  decided_ = Eigen::VectorXd::Zero(N);
  out_ = Eigen::VectorXd::Zero(N);
  frame_ = Eigen::VectorXd::Zero(N);
  pending_ = Eigen::VectorXd::Zero(N);
  initial_ = Eigen::VectorXd::Zero(N);
}

void Controller::Reset(double operating_point) {
  offset_ = operating_point;
  frame_index_ = 0;
  initial_.setConstant(operating_point);
  pending_.setConstant(operating_point);
  frame_.setConstant(operating_point);
  out_.setConstant(operating_point);
  ResetState();
}

const Eigen::VectorXd& Controller::Step(double y, bool valid) {
  valid_ = valid;
  used_y_ = valid ? y : PredictedMeasurement();
  StepState(used_y_, &decided_);
  for (int j = 0; j < decided_.size(); ++j) {
    out_[j] = decided_[j] + offset_;
    if (pre_[j]) {
      frame_[j] = pending_[j];
      pending_[j] = out_[j];
    } else {
      frame_[j] = out_[j];
    }
  }
  ++frame_index_;
  return out_;
}

// ---------------------------------------------------------------------------------------------------

namespace {

// [[Co, Do], [Ak, Bk], [Cp, Dp], [Cd, Dd]]: one product gives the outputs, the next state and the monitors.
Eigen::MatrixXd FusedMatrix(const LinearController& k) {
  const int q = k.order(), N = static_cast<int>(k.Co.rows());
  Eigen::MatrixXd G(N + q + 2, q + 1);
  G.topLeftCorner(N, q) = k.Co;
  G.block(0, q, N, 1) = k.Do;
  G.block(N, 0, q, q) = k.Ak;
  G.block(N, q, q, 1) = k.Bk;
  G.block(N + q, 0, 1, q) = k.Cp;
  G(N + q, q) = k.Dp;
  G.block(N + q + 1, 0, 1, q) = k.Cd;
  G(N + q + 1, q) = k.Dd;
  return G;
}

}  // namespace

ObserverFeedbackController::ObserverFeedbackController(const ObserverFeedbackDesign& d)
    : Controller(d.name, d.timing, d.pre_slot) {
  const LinearController& k = d.controller;
  q_ = k.order();
  N_ = d.N();
  G_ = FusedMatrix(k);
  z_ = Eigen::VectorXd::Zero(q_ + 1);
  r_ = Eigen::VectorXd::Zero(N_ + q_ + 2);
  Reset();
}

void ObserverFeedbackController::ResetState() {
  z_.setZero();
  r_.setZero();
  y_pred_ = 0.0;
}

void ObserverFeedbackController::StepState(double y, Eigen::VectorXd* decided) {
  z_[q_] = y;
  r_.noalias() = G_ * z_;
  *decided = r_.head(N_);
  z_.head(q_) = r_.segment(N_, q_);
  y_pred_ = r_[N_ + q_];
}

// ---------------------------------------------------------------------------------------------------

FeedforwardRepetitiveController::FeedforwardRepetitiveController(const FeedforwardDesign& f)
    : Controller("multirate_feedforward_repetitive", f.c2.timing, f.c2.pre_slot) {
  const ObserverFeedbackDesign& c2 = f.c2;
  const LinearController& k = c2.controller;
  N_ = c2.N();
  q2_ = k.order();
  m2_ = c2.observer.order();
  n2_ = c2.n();
  ho_ = f.harmonic_offset;
  nh_ = static_cast<int>(f.F_dh.cols());
  switch_frame_ = f.switch_frame;
  slot_pre_ = c2.pre_slot;
  has_pre_ = false;
  for (bool b : slot_pre_) has_pre_ |= b;
  G2_ = FusedMatrix(k);
  W2_ = c2.observer.W;
  L2_ = c2.observer.L;
  c2_ = c2.lifted.C;
  F2pre_ = Eigen::MatrixXd::Zero(N_, n2_);
  for (int j = 0; j < N_; ++j)
    if (slot_pre_[j]) F2pre_.row(j) = c2.F.row(j);
  z2_ = Eigen::VectorXd::Zero(q2_ + 1);
  r2_ = Eigen::VectorXd::Zero(N_ + q2_ + 2);
  pend2_ = Eigen::VectorXd::Zero(N_);

  kind_ = f.estimator_kind;
  const GopinathObserver& e = f.estimator;
  Ae_hat_ = e.A_hat;
  be_hat_ = e.b_hat;
  Je_hat_ = e.J_hat;
  Ce_hat_ = e.C_hat;
  de_hat_ = e.d_hat;
  Ae_ = f.full_lifted.A;
  Be_ = f.full_lifted.B;
  Ce_ = f.full_lifted.C;
  de_row_ = Eigen::RowVectorXd::Zero(Ae_.rows());
  de_row_.tail(f.full_disturbance.order()) = f.full_disturbance.c();
  dh_row_ = de_row_.segment(ho_, nh_);
  ve_ = Eigen::VectorXd::Zero(e.order());
  ve_next_ = Eigen::VectorXd::Zero(e.order());
  xe_ = Eigen::VectorXd::Zero(Ae_.rows());
  xbar_ = Eigen::VectorXd::Zero(Ae_.rows());
  const Eigen::Index n = Ae_.rows();
  P0_ = kind_ == EstimatorKind::kKalman ? f.kalman.P0 : Eigen::MatrixXd::Identity(n, n);
  MRVS_CHECK(P0_.rows() == n && P0_.cols() == n, "FeedforwardRepetitiveController: P0 shape");
  r_ = f.kalman.measurement_variance;
  P_ = P0_;
  Ptmp_ = Eigen::MatrixXd::Zero(n, n);
  IKH_ = Eigen::MatrixXd::Zero(n, n);
  xk_ = Eigen::VectorXd::Zero(n);
  K_ = Eigen::VectorXd::Zero(n);
  Pc_ = Eigen::VectorXd::Zero(n);

  A_dd_ = f.A_dd;
  F_dh_ = f.F_dh;
  xdh_ = Eigen::VectorXd::Zero(nh_);
  xdh_next_ = Eigen::VectorXd::Zero(nh_);
  ff_cur_ = Eigen::VectorXd::Zero(N_);
  ff_next_ = Eigen::VectorXd::Zero(N_);
  u_total_ = Eigen::VectorXd::Zero(N_);
  Reset();
}

void FeedforwardRepetitiveController::ResetState() {
  z2_.setZero();
  r2_.setZero();
  ye_pred_ = 0.0;
  d_hat_ = 0.0;
  pend2_.setZero();
  ve_.setZero();
  xk_.setZero();
  P_ = P0_;
  xdh_.setZero();
  ff_cur_.setZero();
  ff_next_.setZero();
  switched_ = false;
  frame_ = 0;
}

// Latches the harmonic estimate and sets C2's state from the estimator's [x_p; x_dc] (x_estimate is the
// full estimate of the frame the switch starts). Without delay this runs before C2's step of that frame
// and C2's observer state is set for the current measurement y. With delay it runs after C2's step of
// the frame before, for the next frame: C2's observer state and pre-slot values are overwritten.
void FeedforwardRepetitiveController::Latch(const Eigen::VectorXd& x, double y, bool next_frame,
                                            Eigen::VectorXd* decided) {
  xdh_ = x.segment(ho_, nh_);
  const auto x_star = x.head(n2_);
  if (!next_frame) {
    z2_.head(m2_).noalias() = W2_ * x_star;
    z2_.head(m2_) -= L2_ * y;
  } else {
    const double y_star = c2_.dot(x_star);
    z2_.head(m2_).noalias() = W2_ * x_star;
    z2_.head(m2_) -= L2_ * y_star;
    r2_[N_ + q2_] = y_star;  // C2's prediction of the next measurement, from the reset state
    // C2's pre-slot values of the next frame: its F x_star on the pre slots (p = E_p^T F x-).
    u_total_.noalias() = F2pre_ * x_star;  // scratch
    for (int j = 0, c = 0; j < N_; ++j)
      if (slot_pre_[j]) {
        z2_[m2_ + c++] = u_total_[j];
        (*decided)[j] = u_total_[j];
      }
  }
  switched_ = true;
}

void FeedforwardRepetitiveController::EstimateFrame(double y) {
  if (kind_ == EstimatorKind::kGopinath) {
    xe_.noalias() = Ce_hat_ * ve_;
    xe_ += de_hat_ * y;
    return;
  }
  if (measurement_valid()) {
    // Joseph form: K = P c^T / (c P c^T + r), P <- (I - K c) P (I - K c)^T + r K K^T (products
    // coefficient-wise into preallocated buffers: no allocation).
    Pc_.noalias() = P_ * Ce_.transpose();
    K_ = Pc_ / (Ce_.dot(Pc_) + r_);
    xk_ += K_ * (y - Ce_.dot(xk_));
    IKH_.noalias() = -K_ * Ce_;
    IKH_.diagonal().array() += 1.0;
    Ptmp_.noalias() = IKH_.lazyProduct(P_);
    P_.noalias() = Ptmp_.lazyProduct(IKH_.transpose());
    P_.noalias() += (r_ * K_) * K_.transpose();
    Ptmp_ = P_.transpose();
    P_ += Ptmp_;
    P_ *= 0.5;
  }
  xe_ = xk_;
}

void FeedforwardRepetitiveController::PredictEstimator(double y) {
  if (kind_ == EstimatorKind::kGopinath) {
    ve_next_.noalias() = Ae_hat_ * ve_;
    ve_next_ += be_hat_ * y;
    ve_next_.noalias() += Je_hat_ * u_total_;
    ve_.swap(ve_next_);
  }
  xbar_.noalias() = Ae_ * xe_;
  xbar_.noalias() += Be_ * u_total_;
  if (kind_ == EstimatorKind::kKalman) {
    xk_ = xbar_;
    Ptmp_.noalias() = Ae_.lazyProduct(P_);
    P_.noalias() = Ptmp_.lazyProduct(Ae_.transpose());
  }
  ye_pred_ = Ce_.dot(xbar_);
}

void FeedforwardRepetitiveController::StepState(double y, Eigen::VectorXd* decided) {
  const int i = frame_;
  // Without delay: the switch frame starts now and uses the current measurement.
  if (!switched_ && !has_pre_ && i >= switch_frame_) {
    EstimateFrame(y);
    Latch(xe_, y, false, decided);
    ff_cur_.noalias() = F_dh_ * xdh_;
  }
  // C2 (its own output only).
  z2_[q2_] = y;
  r2_.noalias() = G2_ * z2_;
  *decided = r2_.head(N_);
  z2_.head(q2_) = r2_.segment(N_, q2_);
  // The complete input of frame i: C2's (pre slots from the step before) plus the feedforward.
  for (int j = 0; j < N_; ++j) u_total_[j] = (slot_pre_[j] ? pend2_[j] : (*decided)[j]) + ff_cur_[j];
  bool latched_now = false;
  if (!switched_) {
    // Estimator (open loop: its estimate is not used before the switch). Driven by y and the total input.
    EstimateFrame(y);
    PredictEstimator(y);
    d_hat_ = de_row_.dot(xe_);
    if (has_pre_ && i + 1 >= switch_frame_) {
      // With delay the next frame's pre slots are decided now: latch the one-step prediction xbar_.
      Latch(xbar_, 0.0, true, decided);
      latched_now = true;
    }
  }
  for (int j = 0; j < N_; ++j)
    if (slot_pre_[j]) pend2_[j] = (*decided)[j];
  // Feedforward of frame i+1, eq (25).
  if (switched_) {
    if (!latched_now) {  // xdh_ is frame i's: report it, then propagate it to frame i+1
      d_hat_ = r2_[N_ + q2_ + 1] + dh_row_.dot(xdh_);
      xdh_next_.noalias() = A_dd_ * xdh_;
      xdh_.swap(xdh_next_);
    }
    ff_next_.noalias() = F_dh_ * xdh_;
  }
  for (int j = 0; j < N_; ++j) (*decided)[j] += slot_pre_[j] ? ff_next_[j] : ff_cur_[j];
  ff_cur_.swap(ff_next_);
  ++frame_;
}

// ---------------------------------------------------------------------------------------------------

std::unique_ptr<Controller> MakeController(const ObserverFeedbackDesign& design) {
  return std::make_unique<ObserverFeedbackController>(design);
}

std::unique_ptr<Controller> MakeController(const FeedforwardDesign& design) {
  return std::make_unique<FeedforwardRepetitiveController>(design);
}

std::unique_ptr<Controller> MakeController(const ControllerDesign& design) {
  if (design.feedforward) return MakeController(*design.feedforward);
  MRVS_CHECK(design.feedback.has_value(), "MakeController: empty design");
  return MakeController(*design.feedback);
}

}  // namespace mrvs::control
