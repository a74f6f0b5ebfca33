#pragma once
// Multirate discretisation of a continuous SISO plant (paper Sec. 2.1, eqs (4)-(7), Fig. 2).
//
// Continuous plant (3):  dx/dt = A_c x + b_c u,  y = c_c x.
// The output is sampled every Ty; within frame i the input takes N values, u_j[i] held on
// (i + mu_{j-1}) Ty <= t < (i + mu_j) Ty, and the state is evaluated at M points (i + nu_k) Ty.
// Lifted model (4)-(5):   x[i+1] = A x[i] + B u[i],  y[i] = C x[i],  u[i] = [u_1 .. u_N]^T,
//   A = e^{A_c Ty},  b_j = int_{(1-mu_j) Ty}^{(1-mu_{j-1}) Ty} e^{A_c tau} b_c dtau.
// Intersample model (6)-(7): x[i + nu_k] = A~_k x[i] + B~_k u[i], A~_k = e^{A_c nu_k Ty},
//   b~_kj = int_{(nu_k-mu_j) Ty}^{(nu_k-mu_{j-1}) Ty} e^{A_c tau} b_c dtau   if mu_j < nu_k,
//         = int_0^{(nu_k-mu_{j-1}) Ty} e^{A_c tau} b_c dtau                 if mu_{j-1} < nu_k <= mu_j,
//         = 0                                                              if nu_k <= mu_{j-1}.
// Every integral is exact: Gamma(t) = int_0^t e^{A_c tau} b_c dtau comes from one block matrix exponential.
#include <vector>

#include <Eigen/Core>

#include "mrvs/control/params.h"

namespace mrvs::control {

/// A continuous-time SISO state-space system (A_c, b_c, c_c).
struct ContinuousSystem {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  Eigen::RowVectorXd c;
  int order() const { return static_cast<int>(A.rows()); }
};

/// The timing of Fig. 2 as fractions of Ty.
struct MultirateTiming {
  double output_period_sec = kDefaultOutputPeriodSec;  // Ty
  std::vector<double> mu;                              // mu_0 .. mu_N: 0 = mu_0 < mu_1 < ... < mu_N = 1   (1)
  std::vector<double> nu;                              // nu_1 .. nu_M: 0 < nu_1 < ... < nu_M = 1          (2)

  int N() const { return static_cast<int>(mu.size()) - 1; }  // input multiplicity
  int M() const { return static_cast<int>(nu.size()); }      // state multiplicity

  /// mu_j = j / N, nu_k = k / M.
  static MultirateTiming Uniform(double output_period_sec, int N, int M);
  /// The grid of a multirate controller for a plant of order `plant_order`: RunTiming::Frame's mu and nu.
  static MultirateTiming FromParams(const TimingParams& params, int plant_order);
  /// Single rate: N = M = 1 (the input is held for the whole Ty).
  static MultirateTiming SingleRate(double output_period_sec);
  /// Throws UserError when (1) or (2) is violated.
  void Validate() const;
};

/// The lifted plant of eqs (4)-(7).
struct LiftedSystem {
  Eigen::MatrixXd A;                     // n x n
  Eigen::MatrixXd B;                     // n x N
  Eigen::RowVectorXd C;                  // 1 x n
  std::vector<Eigen::MatrixXd> A_tilde;  // M blocks, n x n
  std::vector<Eigen::MatrixXd> B_tilde;  // M blocks, n x N
};

LiftedSystem Lift(const ContinuousSystem& plant, const MultirateTiming& timing);

}  // namespace mrvs::control
