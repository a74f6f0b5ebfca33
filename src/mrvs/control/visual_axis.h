#pragma once
// One workspace axis of the visual servo (paper Sec. 4.1) and its exact mapping onto the paper's
// input-disturbance form (8)-(9). Derivation: docs/CONTROL.md, "From target motion to an input disturbance".
//
// Plant (26):  X_c(s) = kp / (s^2 + kd s + kp) u(s),  state x_c = [X_c, dX_c/dt]:
//   d/dt x_c = [[0, 1], [-kp, -kd]] x_c + [0; kp] u.
// The camera measures the error e = X_o - X_c (target minus camera). With eps = [e, de/dt]:
//   d/dt eps = [[0, 1], [-kp, -kd]] eps + [0; -kp] (u - d),   y = [1, 0] eps,                  (8)-(9)
//   d(t) = (X_o'' + kd X_o' + kp X_o) / kp = P_c^{-1} X_o,
// exactly, for any twice differentiable target motion X_o. A target made of a constant and harmonics
// of w_0 gives a d made of the same constant and harmonics (other amplitudes and phases), so the
// disturbance models of eq (24) describe it exactly.
#include <complex>

#include "mrvs/control/lifting.h"
#include "mrvs/control/params.h"

namespace mrvs::control {

/// The plant of one axis, state [X_c, dX_c/dt]: eq (26) for model = "continuous", the continuous
/// equivalent of the arm's sampled inner loop for "sampled_inner_loop"; UserError for invalid parameters
/// (PlantParams::IsValid) or a sampled loop without a continuous equivalent.
ContinuousSystem AxisPlant(const PlantParams& params);

/// The error system (8)-(9) of one axis: state [e, de/dt], input u - d, output e.
ContinuousSystem AxisErrorSystem(const PlantParams& params);

/// d = (a_o + kd v_o + kp x_o) / kp from the target's position x_o, velocity v_o and acceleration a_o.
double EquivalentInputDisturbance(const PlantParams& params, double x_o, double v_o, double a_o);

/// P_c^{-1}(j w) = (kp - w^2 + j kd w) / kp: a target component sin(w t) is the input disturbance
/// |P_c^{-1}(j w)| sin(w t + arg P_c^{-1}(j w)).
std::complex<double> InversePlantResponse(const PlantParams& params, double w_rad_per_sec);

}  // namespace mrvs::control
