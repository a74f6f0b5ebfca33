#pragma once
// Disturbance models of the perfect-rejection design (paper eqs (10), (11), (24)) and the augmented
// plant (12)-(13).
//
//   dx_d/dt = A_cd x_d,  d = c_cd x_d                                                   (10)
// built from blocks, in this order:
//   constant (a_0 of (24)):   A = 0,                        c = 1
//   harmonic k, w = k w_0:    A = [[0, 1], [-w^2, 0]],     c = [1, 0]                 (11)
// with w_0 = 2 pi / T0, so d(t) = a_0 + sum_k a_k cos(k w_0 t) + b_k sin(k w_0 t)  (24).
//
// Augmented system (12)-(13), x = [x_p; x_d]:
//   A_c = [[A_cp, -b_cp c_cd], [0, A_cd]],  b_c = [b_cp; 0],  c_c = [c_cp, 0].
#include <vector>

#include <Eigen/Core>

#include "mrvs/common/param_error.h"
#include "mrvs/control/lifting.h"

namespace mrvs::control {

struct DisturbanceModel {
  bool constant = true;          // the a_0 block
  std::vector<int> harmonics;    // orders k, each a 2-state oscillator at k w_0
  double base_period_sec = 1.0;  // T0

  int order() const { return (constant ? 1 : 0) + 2 * static_cast<int>(harmonics.size()); }
  /// Index of the first state of harmonic number h (0-based, in the order of `harmonics`) within x_d.
  int HarmonicOffset(int h) const { return (constant ? 1 : 0) + 2 * h; }
  double omega0_rad_per_sec() const;

  Eigen::MatrixXd A() const;     // A_cd
  Eigen::RowVectorXd c() const;  // c_cd

  /// base_period_sec positive and the harmonic orders valid (params.h: positive, none repeated, each below
  /// the Nyquist order of Ty, where the sampled disturbance is not observable).
  bool IsValid(double output_period_sec, ParamError* error) const;
};

/// Eqs (12)-(13): the plant (8)-(9) driven by u - d, with d from the model (10).
ContinuousSystem Augment(const ContinuousSystem& plant, const DisturbanceModel& model);

}  // namespace mrvs::control
