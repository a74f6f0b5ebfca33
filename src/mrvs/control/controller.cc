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
  frame_inputs_ = Eigen::VectorXd::Zero(N);
  pending_ = Eigen::VectorXd::Zero(N);
  initial_ = Eigen::VectorXd::Zero(N);
}

void Controller::Reset(double operating_point) {
  operating_point_ = operating_point;
  frame_index_ = 0;
  initial_.setConstant(operating_point);
  pending_.setConstant(operating_point);
  frame_inputs_.setConstant(operating_point);
  out_.setConstant(operating_point);
  ResetState();
}

const Eigen::VectorXd& Controller::Step(double y, bool valid) {
  measurement_valid_ = valid;
  used_measurement_ = valid ? y : PredictedMeasurement();
  StepState(used_measurement_, &decided_);
  for (int j = 0; j < decided_.size(); ++j) {
    out_[j] = decided_[j] + operating_point_;
    if (pre_[j]) {
      frame_inputs_[j] = pending_[j];
      pending_[j] = out_[j];
    } else {
      frame_inputs_[j] = out_[j];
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
    : Controller(d.name, d.timing, d.pre_slot), order_(d.controller.order()), fused_(FusedMatrix(d.controller)) {
  xi_y_ = Eigen::VectorXd::Zero(order_ + 1);
  product_ = Eigen::VectorXd::Zero(fused_.rows());
  Reset();
}

void ObserverFeedbackController::ResetState() {
  xi_y_.setZero();
  product_.setZero();
}

void ObserverFeedbackController::StepState(double y, Eigen::VectorXd* decided) {
  const int N = num_inputs();
  xi_y_[order_] = y;
  product_.noalias() = fused_ * xi_y_;
  *decided = product_.head(N);
  xi_y_.head(order_) = product_.segment(N, order_);
}

// ---------------------------------------------------------------------------------------------------

FeedforwardRepetitiveController::Model::Model(const FeedforwardDesign& f) {
  const ObserverFeedbackDesign& c2 = f.c2;
  const int N = c2.N();
  c2_order = c2.controller.order();
  c2_observer_order = c2.observer.order();
  c2_states = c2.n();
  c2_fused = FusedMatrix(c2.controller);
  c2_W = c2.observer.W;
  c2_L = c2.observer.L;
  c2_C = c2.lifted.C;
  c2_F_pre = Eigen::MatrixXd::Zero(N, c2_states);
  for (int j = 0; j < N; ++j)
    if (c2.pre_slot[j]) c2_F_pre.row(j) = c2.F.row(j);
  for (bool pre : c2.pre_slot) has_pre_slots |= pre;

  estimator_kind = f.estimator_kind;
  full_A = f.full_lifted.A;
  full_B = f.full_lifted.B;
  full_C = f.full_lifted.C;
  gopinath = f.estimator;
  const Eigen::Index n = full_A.rows();
  P0 = estimator_kind == EstimatorKind::kKalman ? f.kalman.P0 : Eigen::MatrixXd::Identity(n, n);
  MRVS_CHECK(P0.rows() == n && P0.cols() == n, "FeedforwardRepetitiveController: P0 shape");
  measurement_variance = f.kalman.measurement_variance;
  c_d = Eigen::RowVectorXd::Zero(n);
  c_d.tail(f.full_disturbance.order()) = f.full_disturbance.c();

  switch_frame = f.switch_frame;
  harmonic_offset = f.harmonic_offset;
  harmonic_states = static_cast<int>(f.F_dh.cols());
  c_dh = c_d.segment(harmonic_offset, harmonic_states);
  A_dd = f.A_dd;
  F_dh = f.F_dh;
}

FeedforwardRepetitiveController::Data::Data(const Model& m, int N) {
  const Eigen::Index n = m.full_A.rows();
  c2_xi_y = Eigen::VectorXd::Zero(m.c2_order + 1);
  c2_product = Eigen::VectorXd::Zero(m.c2_fused.rows());
  c2_pending = Eigen::VectorXd::Zero(N);
  v_hat = Eigen::VectorXd::Zero(m.gopinath.order());
  x_kalman = Eigen::VectorXd::Zero(n);
  P = m.P0;
  x_dh = Eigen::VectorXd::Zero(m.harmonic_states);
  u_ff = Eigen::VectorXd::Zero(N);
  u_ff_next = Eigen::VectorXd::Zero(N);
  u = Eigen::VectorXd::Zero(N);
  x_hat = Eigen::VectorXd::Zero(n);
  x_pred = Eigen::VectorXd::Zero(n);
  v_hat_next = Eigen::VectorXd::Zero(m.gopinath.order());
  K = Eigen::VectorXd::Zero(n);
  PCt = Eigen::VectorXd::Zero(n);
  I_minus_KC = Eigen::MatrixXd::Zero(n, n);
  P_scratch = Eigen::MatrixXd::Zero(n, n);
  x_dh_next = Eigen::VectorXd::Zero(m.harmonic_states);
  c2_pre_latch = Eigen::VectorXd::Zero(N);
}

FeedforwardRepetitiveController::FeedforwardRepetitiveController(const FeedforwardDesign& f)
    : Controller("multirate_feedforward_repetitive", f.c2.timing, f.c2.pre_slot), model_(f), data_(model_, f.c2.N()) {
  Reset();
}

void FeedforwardRepetitiveController::ResetState() {
  Data& d = data_;
  d.c2_xi_y.setZero();
  d.c2_product.setZero();
  d.y_pred = 0.0;
  d.disturbance_estimate = 0.0;
  d.c2_pending.setZero();
  d.v_hat.setZero();
  d.x_kalman.setZero();
  d.P = model_.P0;
  d.x_dh.setZero();
  d.u_ff.setZero();
  d.u_ff_next.setZero();
  d.switched = false;
}

// Latches the harmonic estimate and sets C2's state from the estimator's [x_p; x_dc] (x_estimate is the
// full estimate of the frame the switch starts). Without delay this runs before C2's step of that frame
// and C2's observer state is set for the current measurement y. With delay it runs after C2's step of
// the frame before, for the next frame: C2's observer state and pre-slot values are overwritten.
void FeedforwardRepetitiveController::Latch(const Eigen::VectorXd& x, double y, bool next_frame,
                                            Eigen::VectorXd* decided) {
  const Model& m = model_;
  Data& d = data_;
  const int N = num_inputs();
  d.x_dh = x.segment(m.harmonic_offset, m.harmonic_states);
  const auto x_star = x.head(m.c2_states);
  if (!next_frame) {
    d.c2_xi_y.head(m.c2_observer_order).noalias() = m.c2_W * x_star;
    d.c2_xi_y.head(m.c2_observer_order) -= m.c2_L * y;
  } else {
    const double y_star = m.c2_C.dot(x_star);
    d.c2_xi_y.head(m.c2_observer_order).noalias() = m.c2_W * x_star;
    d.c2_xi_y.head(m.c2_observer_order) -= m.c2_L * y_star;
    d.c2_product[N + m.c2_order] = y_star;  // C2's prediction of the next measurement, from the reset state
    // C2's pre-slot values of the next frame: its F x_star on the pre slots (p = E_p^T F x-).
    d.c2_pre_latch.noalias() = m.c2_F_pre * x_star;
    for (int j = 0, c = 0; j < N; ++j)
      if (pre_slot(j)) {
        d.c2_xi_y[m.c2_observer_order + c++] = d.c2_pre_latch[j];
        (*decided)[j] = d.c2_pre_latch[j];
      }
  }
  d.switched = true;
}

void FeedforwardRepetitiveController::EstimateFrame(double y) {
  const Model& m = model_;
  Data& d = data_;
  if (m.estimator_kind == EstimatorKind::kGopinath) {
    d.x_hat.noalias() = m.gopinath.C_hat * d.v_hat;
    d.x_hat += m.gopinath.d_hat * y;
    return;
  }
  if (measurement_valid()) {
    // Joseph form: K = P c^T / (c P c^T + r), P <- (I - K c) P (I - K c)^T + r K K^T (products
    // coefficient-wise into preallocated buffers: no allocation).
    d.PCt.noalias() = d.P * m.full_C.transpose();
    d.K = d.PCt / (m.full_C.dot(d.PCt) + m.measurement_variance);
    d.x_kalman += d.K * (y - m.full_C.dot(d.x_kalman));
    d.I_minus_KC.noalias() = -d.K * m.full_C;
    d.I_minus_KC.diagonal().array() += 1.0;
    d.P_scratch.noalias() = d.I_minus_KC.lazyProduct(d.P);
    d.P.noalias() = d.P_scratch.lazyProduct(d.I_minus_KC.transpose());
    d.P.noalias() += (m.measurement_variance * d.K) * d.K.transpose();
    d.P_scratch = d.P.transpose();
    d.P += d.P_scratch;
    d.P *= 0.5;
  }
  d.x_hat = d.x_kalman;
}

void FeedforwardRepetitiveController::PredictEstimator(double y) {
  const Model& m = model_;
  Data& d = data_;
  if (m.estimator_kind == EstimatorKind::kGopinath) {
    d.v_hat_next.noalias() = m.gopinath.A_hat * d.v_hat;
    d.v_hat_next += m.gopinath.b_hat * y;
    d.v_hat_next.noalias() += m.gopinath.J_hat * d.u;
    d.v_hat.swap(d.v_hat_next);
  }
  d.x_pred.noalias() = m.full_A * d.x_hat;
  d.x_pred.noalias() += m.full_B * d.u;
  if (m.estimator_kind == EstimatorKind::kKalman) {
    d.x_kalman = d.x_pred;
    d.P_scratch.noalias() = m.full_A.lazyProduct(d.P);
    d.P.noalias() = d.P_scratch.lazyProduct(m.full_A.transpose());
  }
  d.y_pred = m.full_C.dot(d.x_pred);
}

void FeedforwardRepetitiveController::StepState(double y, Eigen::VectorXd* decided) {
  const Model& m = model_;
  Data& d = data_;
  const int N = num_inputs();
  const int i = frame();
  // Without delay: the switch frame starts now and uses the current measurement.
  if (!d.switched && !m.has_pre_slots && i >= m.switch_frame) {
    EstimateFrame(y);
    Latch(d.x_hat, y, false, decided);
    d.u_ff.noalias() = m.F_dh * d.x_dh;
  }
  // C2 (its own output only).
  d.c2_xi_y[m.c2_order] = y;
  d.c2_product.noalias() = m.c2_fused * d.c2_xi_y;
  *decided = d.c2_product.head(N);
  d.c2_xi_y.head(m.c2_order) = d.c2_product.segment(N, m.c2_order);
  // The complete input of frame i: C2's (pre slots from the step before) plus the feedforward.
  for (int j = 0; j < N; ++j) d.u[j] = (pre_slot(j) ? d.c2_pending[j] : (*decided)[j]) + d.u_ff[j];
  bool latched_now = false;
  if (!d.switched) {
    // Estimator (open loop: its estimate is not used before the switch). Driven by y and the total input.
    EstimateFrame(y);
    PredictEstimator(y);
    d.disturbance_estimate = m.c_d.dot(d.x_hat);
    if (m.has_pre_slots && i + 1 >= m.switch_frame) {
      // With delay the next frame's pre slots are decided now: latch the one-step prediction x_pred.
      Latch(d.x_pred, 0.0, true, decided);
      latched_now = true;
    }
  }
  for (int j = 0; j < N; ++j)
    if (pre_slot(j)) d.c2_pending[j] = (*decided)[j];
  // Feedforward of frame i+1, eq (25).
  if (d.switched) {
    if (!latched_now) {  // x_dh is frame i's: report it, then propagate it to frame i+1
      d.disturbance_estimate = d.c2_product[N + m.c2_order + 1] + m.c_dh.dot(d.x_dh);
      d.x_dh_next.noalias() = m.A_dd * d.x_dh;
      d.x_dh.swap(d.x_dh_next);
    }
    d.u_ff_next.noalias() = m.F_dh * d.x_dh;
  }
  for (int j = 0; j < N; ++j) (*decided)[j] += pre_slot(j) ? d.u_ff_next[j] : d.u_ff[j];
  d.u_ff.swap(d.u_ff_next);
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
