#pragma once
// Exact analysis of one axis of the visual loop on the linear model (no images):
//  - AxisSimulation: the plant (26) under the controller's held inputs, solved exactly between input
//    changes (matrix exponential), the target motion X_o(t) given analytically; the controller gets
//    y[i] = X_o(i Ty) - X_c(i Ty). Dense output at any t, and integrals of the squared error by
//    Gauss-Legendre quadrature on each input slot (where the error is smooth), exact to round-off.
//  - LiftedLoop: the closed loop of the lifted plant and a LinearController, for the frequency responses
//    at the sampling instants: S = e / X_o and T = X_c / X_o for X_o(t) = e^{j w t} in steady state,
//    S, T evaluated at z = e^{j w Ty} (docs/CONTROL.md, "Frequency responses").
#include <complex>
#include <functional>
#include <map>
#include <set>
#include <vector>

#include <Eigen/Core>

#include "mrvs/control/controller.h"
#include "mrvs/control/design.h"
#include "mrvs/control/lifting.h"
#include "mrvs/control/params.h"

namespace mrvs::control {

/// Nodes and weights of n-point Gauss-Legendre quadrature on [-1, 1] (Newton on Legendre polynomials).
struct GaussLegendre {
  std::vector<double> x, w;
  static GaussLegendre Make(int n);
};

/// A target motion along one axis: position [m] and velocity [m/s] as functions of t [s].
struct AxisTarget {
  std::function<double(double)> position;
  std::function<double(double)> velocity;
};

class AxisSimulation {
 public:
  /// The plant starts at rest at X_c(0) = initial_position_m, which is also the controller's operating point.
  AxisSimulation(const PlantParams& plant, AxisTarget target, double initial_position_m);

  /// Resets `controller` and runs whole frames until at least duration_sec is covered.
  void Run(Controller* controller, double duration_sec);

  /// Plant state [X_c, dX_c/dt] at t (exact), 0 <= t <= end_time().
  Eigen::Vector2d PlantState(double t) const;
  double Error(double t) const;          // e = X_o - X_c
  double ErrorVelocity(double t) const;  // de/dt
  double TargetPosition(double t) const { return target_.position(t); }
  /// Frames whose measurement is missing (the controller gets valid = false), as a pipeline fault would make.
  std::set<int> missing_frames;

  /// int_{t0}^{t1} e(t)^2 dt and int_{t0}^{t1} X_o(t)^2 dt, Gauss-Legendre (quadrature_points per slot piece).
  double SquaredErrorIntegral(double t0, double t1) const;
  double SquaredTargetIntegral(double t0, double t1) const;
  int quadrature_points = 8;

  double end_time() const { return slot_t_.empty() ? 0.0 : slot_t_.back(); }
  /// The input held in the slot that contains t (the position command [m]).
  double InputAt(double t) const;
  /// Every measurement taken, y[i] = e(i Ty) (missing ones included: what the camera would have seen).
  const std::vector<double>& measurements() const { return y_; }

 private:
  struct Propagator {
    Eigen::Matrix2d Phi;
    Eigen::Vector2d Gamma;
  };
  const Propagator& PropagatorFor(double tau) const;
  int SlotOf(double t) const;
  double Integral(double t0, double t1, bool error) const;

  Eigen::Matrix2d A_;
  Eigen::Vector2d b_;
  AxisTarget target_;
  double x0_;
  std::vector<double> slot_t_;           // slot start times, then the end time
  std::vector<Eigen::Vector2d> slot_x_;  // plant state at each slot start
  std::vector<double> slot_u_;           // input held in each slot
  std::vector<double> y_;
  mutable std::map<long long, Propagator> cache_;  // by tau in units of 1e-12 s
};

/// Closed loop of the lifted axis plant (26) (absolute state x_c) and a lifted controller:
///   [x_c; xi][i+1] = A_cl [x_c; xi][i] + B_cl r[i],  r[i] = X_o(i Ty)
///   e[i] = C_e [x_c; xi] + r[i],   X_c[i] = C_t [x_c; xi].
struct LiftedLoop {
  Eigen::MatrixXd A_cl;
  Eigen::VectorXd B_cl;
  Eigen::RowVectorXd C_e;
  Eigen::RowVectorXd C_t;
  double output_period_sec = kDefaultOutputPeriodSec;
};
LiftedLoop CloseLoop(const PlantParams& plant, const MultirateTiming& timing, const LinearController& controller);

struct FrequencyPoint {
  double freq_hz = 0.0;
  std::complex<double> S, T;
};
/// S(z) = 1 + C_e (zI - A_cl)^{-1} B_cl and T(z) = C_t (zI - A_cl)^{-1} B_cl at z = e^{j 2 pi f Ty}.
FrequencyPoint EvaluateLoop(const LiftedLoop& loop, double freq_hz);

/// The sampled-instant loop of any designed controller: for the feedforward design, C2 (after the
/// switch the feedforward path is open loop and does not depend on the target motion).
LiftedLoop CloseLoop(const PlantParams& plant, const ControllerDesign& design);

/// E_R(k) of eq (28) for X_o(t) = sin(w t): the controller runs from rest at 0, and
///   E_R^2 = int_{t_s}^{t_s + window} e^2 dt / int_{t_s}^{t_s + window} X_o^2 dt.
double ErrorRatio(const PlantParams& plant, Controller* controller, double w_rad_per_sec, double settle_time_sec,
                  double window_sec);

}  // namespace mrvs::control
