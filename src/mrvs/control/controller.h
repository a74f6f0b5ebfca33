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
  const Eigen::VectorXd& frame_inputs() const { return frame_; }
  /// Number of Steps since Reset (the index i of the next measurement).
  int frame() const { return frame_index_; }
  /// The measurement the last Step used (its prediction when the measurement was missing).
  double used_measurement() const { return used_y_; }
  /// The estimated equivalent input disturbance d^[i] = c_cd x^_d[i] of the last Step's frame [m].
  virtual double disturbance_estimate() const = 0;
  /// Feedforward repetitive controller: whether the switch has latched the disturbance estimate.
  virtual bool switched() const { return false; }

 protected:
  Controller(std::string name, MultirateTiming timing, std::vector<bool> pre);
  virtual void ResetState() = 0;
  /// The one-step prediction of the next measurement (without the operating point: in error units).
  virtual double PredictedMeasurement() const = 0;
  /// Writes the N values decided at this step, without the operating point.
  virtual void StepState(double y, Eigen::VectorXd* decided) = 0;
  /// Whether the measurement of the current Step is real (false: StepState gets its prediction).
  bool measurement_valid() const { return valid_; }

 private:
  std::string name_;
  MultirateTiming timing_;
  std::vector<bool> pre_;
  double offset_ = 0.0;
  double used_y_ = 0.0;
  bool valid_ = true;
  int frame_index_ = 0;
  Eigen::VectorXd decided_, out_, frame_, pending_, initial_;
};

/// `multirate`, `multirate_feedback_repetitive` and `single_rate`: the LinearController of the design,
/// one matrix-vector product per step:
///   [out; xi[i+1]; y-[i+1]; d^[i]] = [[Co, Do], [Ak, Bk], [Cp, Dp], [Cd, Dd]] [xi[i]; y[i]]
class ObserverFeedbackController final : public Controller {
 public:
  explicit ObserverFeedbackController(const ObserverFeedbackDesign& design);
  double disturbance_estimate() const override { return r_[N_ + q_ + 1]; }

 private:
  void ResetState() override;
  double PredictedMeasurement() const override { return y_pred_; }
  void StepState(double y, Eigen::VectorXd* decided) override;
  Eigen::MatrixXd G_;
  Eigen::VectorXd z_;  // [xi; y]
  Eigen::VectorXd r_;  // [out; xi[i+1]; y-[i+1]; d^[i]]
  double y_pred_ = 0.0;
  int q_ = 0;
  int N_ = 0;
};

/// `multirate_feedforward_repetitive` (Sec. 3.2, Fig. 4); see FeedforwardDesign for the structure.
/// The Kalman estimator (the default) runs on fixed-size buffers set up by the constructor: a Joseph-form
/// measurement update for every real measurement (a missing one: prediction only), then the exact
/// prediction with the total input u[i].
class FeedforwardRepetitiveController final : public Controller {
 public:
  explicit FeedforwardRepetitiveController(const FeedforwardDesign& design);
  bool switched() const override { return switched_; }
  /// Before the switch the estimator's d^; after it C2's constant estimate plus the latched harmonics.
  double disturbance_estimate() const override { return d_hat_; }

 private:
  void ResetState() override;
  /// Before the switch the estimator's prediction (it models every harmonic), after it C2's.
  double PredictedMeasurement() const override { return switched_ ? r2_[N_ + q2_] : ye_pred_; }
  void StepState(double y, Eigen::VectorXd* decided) override;
  void Latch(const Eigen::VectorXd& x_estimate, double y_for_c2, bool next_frame, Eigen::VectorXd* decided);
  /// The estimator's estimate xe_ of the current frame from y (Kalman: the measurement update).
  void EstimateFrame(double y);
  /// The estimator's step to the next frame with the total input u_total_; sets xbar_, ye_pred_.
  void PredictEstimator(double y);

  int N_ = 0, q2_ = 0, m2_ = 0, n2_ = 0, ho_ = 0, nh_ = 0, switch_frame_ = 0;
  bool has_pre_ = false;
  std::vector<bool> slot_pre_;  // C2's pre slots (the controller's)
  // C2
  Eigen::MatrixXd G2_;  // [[Co, Do], [Ak, Bk]] of C2
  Eigen::MatrixXd W2_;  // C2's observer complement rows
  Eigen::VectorXd L2_;
  Eigen::RowVectorXd c2_;
  Eigen::MatrixXd F2pre_;  // rows of C2's F for the pre slots, zero elsewhere (N x n2)
  Eigen::VectorXd z2_, r2_, pend2_;
  // estimator (full model)
  EstimatorKind kind_ = EstimatorKind::kKalman;
  Eigen::MatrixXd Ae_hat_, Je_hat_, Ce_hat_, Ae_, Be_;
  // Kalman: estimate xk_ (after EstimateFrame the frame's, after PredictEstimator the next frame's
  // prediction) and covariance P_; the rest are scratch.
  Eigen::MatrixXd P0_, P_, Ptmp_, IKH_;
  Eigen::VectorXd xk_, K_, Pc_;
  double r_ = 1.0;
  Eigen::VectorXd be_hat_, de_hat_;
  Eigen::RowVectorXd Ce_, de_row_, dh_row_;  // C of the full model; c_cd on the full state; on x_dh
  double ye_pred_ = 0.0, d_hat_ = 0.0;
  Eigen::VectorXd ve_, ve_next_, xe_, xbar_;
  // feedforward (25)
  Eigen::MatrixXd A_dd_, F_dh_;
  Eigen::VectorXd xdh_, xdh_next_, ff_cur_, ff_next_, u_total_;
  bool switched_ = false;
  int frame_ = 0;
};

std::unique_ptr<Controller> MakeController(const ControllerDesign& design);
std::unique_ptr<Controller> MakeController(const ObserverFeedbackDesign& design);
std::unique_ptr<Controller> MakeController(const FeedforwardDesign& design);

}  // namespace mrvs::control
