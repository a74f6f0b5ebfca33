#pragma once
// The running controllers of the visual loop, one per workspace axis, behind one small interface.
//
// Period: one Step per output period Ty, called when the measurement y[i] = e(i Ty) is available
// (t = i Ty + Td). Input: y[i], the sampled error e = X_o - X_c of the axis [m].
// Output: N input values (position commands [m]), one per slot j = 1..N of Fig. 2, slot j starting at
// mu_{j-1} Ty into its frame. Slot j is a "pre" slot when it starts before the measurement of its
// frame arrives (mu_{j-1} Ty < Td, see design.h): the value Step(y[i]) returns for it belongs to frame
// i+1; every other value belongs to frame i. With Td = 0 every value belongs to frame i.
// The pre-slot values of frame 0 (decided before any measurement) are initial_inputs().
//
// A missing measurement (valid = false: no feature found, frame dropped) is replaced by the controller's
// one-step prediction of it, y-[i] = C (A x^[i-1] + B u[i-1]): the observer runs open loop for that frame.
//
// Outputs are offset by an operating point (Reset(p)): the design is linear about rest, and the camera
// starts at rest at p = X_c(0). Design once (design.h), step many times: Step() does not allocate.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mrvs/control/design.h"

namespace mrvs::control {

class Controller {
 public:
  virtual ~Controller() = default;
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  const std::string& name() const { return name_; }
  int num_inputs() const { return timing_.N(); }
  double output_period_sec() const { return timing_.output_period_sec; }
  /// mu_0 .. mu_N: slot j (1-based) runs from (i + mu_{j-1}) Ty to (i + mu_j) Ty.
  const std::vector<double>& mu() const { return timing_.mu; }
  /// Whether slot j (0-based) is decided one frame ahead (see the header).
  bool pre_slot(int j) const { return pre_[j]; }
  const std::vector<bool>& pre_slots() const { return pre_; }

  /// Back to frame 0 with every state at rest; every output is offset by operating_point.
  void Reset(double operating_point = 0.0);
  /// Frame 0's values for the pre slots (the operating point: the controller starts at rest).
  const Eigen::VectorXd& initial_inputs() const { return initial_; }
  /// One frame: y[i] in, the N values decided now out (see the header). Reference valid until the next call.
  const Eigen::VectorXd& Step(double y, bool valid = true);
  /// The complete input u[i] of the frame of the last Step (its pre slots decided one Step earlier).
  const Eigen::VectorXd& frame_inputs() const { return frame_inputs_; }
  /// Number of Steps since Reset (the index i of the next measurement).
  int frame() const { return frame_index_; }
  /// The measurement the last Step used (its prediction when the measurement was missing).
  double used_measurement() const { return used_measurement_; }
  /// The estimated equivalent input disturbance d^[i] = c_cd x^_d[i] of the last Step's frame [m].
  virtual double disturbance_estimate() const = 0;
  /// Feedforward repetitive controller: whether the switch has latched the disturbance estimate.
  virtual bool switched() const { return false; }

 protected:
  Controller(std::string name, MultirateTiming timing, std::vector<bool> pre);
  virtual void ResetState() = 0;
  /// The one-step prediction of the next measurement (without the operating point: in error units).
  virtual double PredictedMeasurement() const = 0;
  /// Writes the N values decided at this step, without the operating point. frame() is the index i of y.
  virtual void StepState(double y, Eigen::VectorXd* decided) = 0;
  /// Whether the measurement of the current Step is real (false: StepState gets its prediction).
  bool measurement_valid() const { return measurement_valid_; }

 private:
  // Fixed by the design.
  std::string name_;
  MultirateTiming timing_;
  std::vector<bool> pre_;  // one flag per slot: decided one frame ahead
  // The run, set by Reset and Step.
  double operating_point_ = 0.0;  // added to every output
  double used_measurement_ = 0.0;
  bool measurement_valid_ = true;
  int frame_index_ = 0;           // Steps since Reset
  Eigen::VectorXd decided_;       // StepState's N values, without the operating point
  Eigen::VectorXd out_;           // decided_ plus the operating point: what Step returns
  Eigen::VectorXd frame_inputs_;  // u[i] of the last Step's frame
  Eigen::VectorXd pending_;       // the pre-slot values decided for the next frame (post slots unused)
  Eigen::VectorXd initial_;       // frame 0's pre-slot values
};

/// `multirate`, `multirate_feedback_repetitive` and `single_rate`: the LinearController of the design,
/// one matrix-vector product per step:
///   [out; xi[i+1]; y-[i+1]; d^[i]] = [[Co, Do], [Ak, Bk], [Cp, Dp], [Cd, Dd]] [xi[i]; y[i]]
class ObserverFeedbackController final : public Controller {
 public:
  explicit ObserverFeedbackController(const ObserverFeedbackDesign& design);
  double disturbance_estimate() const override { return product_[num_inputs() + order_ + 1]; }

 private:
  void ResetState() override;
  double PredictedMeasurement() const override { return product_[num_inputs() + order_]; }
  void StepState(double y, Eigen::VectorXd* decided) override;
  // Fixed by the design.
  const int order_;              // q: the length of the controller state xi (LinearController)
  const Eigen::MatrixXd fused_;  // [[Co, Do], [Ak, Bk], [Cp, Dp], [Cd, Dd]], (N + q + 2) x (q + 1)
  // The run, zero after ResetState.
  Eigen::VectorXd xi_y_;     // [xi[i]; y[i]]: xi from the step before, y from this one
  Eigen::VectorXd product_;  // [out[i]; xi[i+1]; y-[i+1]; d^[i]] = fused_ xi_y_ of the last step
};

/// `multirate_feedforward_repetitive` (Sec. 3.2, Fig. 4); see FeedforwardDesign for the structure.
/// The Kalman estimator (the default) runs on fixed-size buffers set up by the constructor: a Joseph-form
/// measurement update for every real measurement (a missing one: prediction only), then the exact
/// prediction with the total input u[i].
/// The members are a Model, what the design fixes (const after the constructor), and a Data, the run's
/// state (back at rest after ResetState) and the step's scratch buffers (written before they are read).
class FeedforwardRepetitiveController final : public Controller {
 public:
  explicit FeedforwardRepetitiveController(const FeedforwardDesign& design);
  bool switched() const override { return data_.switched; }
  /// Before the switch the estimator's d^; after it C2's constant estimate plus the latched harmonics.
  double disturbance_estimate() const override { return data_.disturbance_estimate; }

 private:
  struct Model {
    explicit Model(const FeedforwardDesign& design);
    // C2 of Fig. 4: the `multirate` design on [x_p; x_dc] (the constant of (24) only), no internal model.
    int c2_order = 0;            // q: the length of C2's controller state xi = [v^; p] (LinearController)
    int c2_observer_order = 0;   // n2 - 1: the length of C2's observer state v^ (15)
    int c2_states = 0;           // n2: the length of C2's augmented state [x_p; x_dc] (12)
    Eigen::MatrixXd c2_fused;    // C2's [[Co, Do], [Ak, Bk], [Cp, Dp], [Cd, Dd]], as ObserverFeedbackController
    Eigen::MatrixXd c2_W;        // W of C2's observer: v^ = W x* - L y gives the estimate (16) T^-1 [y; W x*]
    Eigen::VectorXd c2_L;        // L of C2's observer (observer.h)
    Eigen::RowVectorXd c2_C;     // C of C2's lifted model (5): y = C [x_p; x_dc]
    Eigen::MatrixXd c2_F_pre;    // C2's F of (17) on the pre slots, zero rows elsewhere (N x n2)
    bool has_pre_slots = false;  // Td > 0: some slot is decided one frame ahead (design.h)
    // The estimator of the full model, x = [x_p; x_dc; x_dh] with every harmonic of (24).
    EstimatorKind estimator_kind = EstimatorKind::kKalman;  // Kalman filter or Gopinath observer (design.h)
    // Its lifted model and the two estimators' constants.
    Eigen::MatrixXd full_A;             // A of the full model lifted (4): x[i+1] = A x[i] + B u[i]
    Eigen::MatrixXd full_B;             // B of (4), n x N
    Eigen::RowVectorXd full_C;          // C of (5): y[i] = C x[i]
    GopinathObserver gopinath;          // kGopinath: the observer (15)-(16) of the full model
    Eigen::MatrixXd P0;                 // kKalman: the prior covariance (KalmanEstimatorDesign); kGopinath: I, unused
    double measurement_variance = 0.0;  // kKalman: r, the variance of y
    Eigen::RowVectorXd c_d;             // c_cd of (10) on the full state: d^ = c_d x^
    // The switch and the feedforward (25).
    int switch_frame = 0;     // i_s: the first frame at or after t0 (Sec. 3.2)
    int harmonic_offset = 0;  // the index of x_dh in the full state
    int harmonic_states = 0;  // the length of x_dh: two per harmonic (11)
    Eigen::RowVectorXd c_dh;  // c_cd on x_dh alone: the harmonics' share of d^
    Eigen::MatrixXd A_dd;     // e^{A_cd,h Ty} of the harmonic block: x^_dh[i+1] = A_dd x^_dh[i] (25)
    Eigen::MatrixXd F_dh;     // the harmonic columns of F_d (22): u_ff = F_dh x^_dh
  };

  struct Data {
    Data(const Model& model, int num_inputs);
    // The run: carried from one step to the next.
    Eigen::VectorXd c2_xi_y;            // C2's [xi[i]; y[i]]: xi from the step before, y from this one
    Eigen::VectorXd c2_product;         // C2's [out[i]; xi[i+1]; y-[i+1]; d^[i]] = c2_fused c2_xi_y of the last step
    Eigen::VectorXd c2_pending;         // C2's own values for the next frame's pre slots (post slots: 0)
    Eigen::VectorXd v_hat;              // kGopinath: the observer state v^[i] (15)
    Eigen::VectorXd x_kalman;           // kKalman: x^[i|i] after the update, x^[i+1|i] after the prediction
    Eigen::MatrixXd P;                  // kKalman: the covariance of x_kalman
    double y_pred = 0.0;                // the estimator's prediction C x-[i+1] of the next measurement
    double disturbance_estimate = 0.0;  // see disturbance_estimate()
    bool switched = false;              // the switch has latched x^_dh
    Eigen::VectorXd x_dh;               // after the switch: the latched x^_dh, propagated by (25)
    Eigen::VectorXd u_ff;               // F_dh x^_dh of frame i (0 before the switch)
    Eigen::VectorXd u_ff_next;          // F_dh x^_dh of frame i+1 (0 before the switch)
    // Scratch of one step.
    Eigen::VectorXd u;             // u[i]: C2's input of frame i plus u_ff, the estimator's input
    Eigen::VectorXd x_hat;         // the estimator's x^[i] (16) (kGopinath) or x^[i|i] (kKalman)
    Eigen::VectorXd x_pred;        // x-[i+1] = A x^[i] + B u[i]
    Eigen::VectorXd v_hat_next;    // kGopinath: v^[i+1]
    Eigen::VectorXd K;             // kKalman: the gain P C^T / (C P C^T + r)
    Eigen::VectorXd PCt;           // kKalman: P C^T
    Eigen::MatrixXd I_minus_KC;    // kKalman: I - K C
    Eigen::MatrixXd P_scratch;     // kKalman: the middle product of an update, then P^T
    Eigen::VectorXd x_dh_next;     // A_dd x^_dh
    Eigen::VectorXd c2_pre_latch;  // C2's F x* at a latch with delay: its values for the pre slots
  };

  void ResetState() override;
  /// Before the switch the estimator's prediction (it models every harmonic), after it C2's.
  double PredictedMeasurement() const override {
    return data_.switched ? data_.c2_product[num_inputs() + model_.c2_order] : data_.y_pred;
  }
  void StepState(double y, Eigen::VectorXd* decided) override;
  void Latch(const Eigen::VectorXd& x_estimate, double y_for_c2, bool next_frame, Eigen::VectorXd* decided);
  /// The estimator's estimate x_hat of the current frame from y (Kalman: the measurement update).
  void EstimateFrame(double y);
  /// The estimator's step to the next frame with the total input u; sets x_pred, y_pred.
  void PredictEstimator(double y);

  const Model model_;
  Data data_;
};

std::unique_ptr<Controller> MakeController(const ControllerDesign& design);
std::unique_ptr<Controller> MakeController(const ObserverFeedbackDesign& design);
std::unique_ptr<Controller> MakeController(const FeedforwardDesign& design);

}  // namespace mrvs::control
