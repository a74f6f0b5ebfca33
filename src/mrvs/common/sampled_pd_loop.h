#pragma once
// The arm's digital workspace loop of one axis, exactly at its samples (docs/ARM.md): a double integrator
// under a zero-order hold of period h, closed by the PD kp, kd on the samples,
//   s[k+1] = A s[k] + b r[k],  A = Phi - Gamma [kp kd],  b = Gamma kp,  Phi = [[1, h], [0, 1]],
//   Gamma = [h^2/2; h],  s = (position, velocity),
// the model that both the arm's analysis (arm/inner_loop_model.h) and the visual controller's design
// (control/visual_axis.h, plant.model = sampled_inner_loop) use.
#include <Eigen/Core>

namespace mrvs {

struct SampledPdLoop {
  Eigen::Matrix2d A;
  Eigen::Vector2d b;
};

inline SampledPdLoop SampledPdLoopOf(double kp, double kd, double h) {
  SampledPdLoop m;
  m.A << 1.0 - kp * h * h / 2.0, h - kd * h * h / 2.0, -kp * h, 1.0 - kd * h;
  m.b << kp * h * h / 2.0, kp * h;
  return m;
}

}  // namespace mrvs
