#pragma once
// Integration of the continuous arm dynamics (model.h) over one arm period with the joint torque held
// (zero-order hold of the digital controller): the classical fourth-order Runge-Kutta method with a
// fixed step h / n, state x = (q, q'), x' = (q', M(q)^-1 (tau - c(q, q') - f(q'))).
// Its global error is O((h/n)^4); docs/ARM.md gives the measured size (tests/arm/integrator_test.cc).
#include <Eigen/Core>

#include "mrvs/arm/model.h"

namespace mrvs::arm {

struct JointState {
  Eigen::Vector2d q_rad = Eigen::Vector2d::Zero();
  Eigen::Vector2d qd_rad_per_sec = Eigen::Vector2d::Zero();
};

/// Advances *s by duration_sec with tau_nm held, in `substeps` RK4 steps.
void IntegrateHeldTorque(const ArmModel& model, const Eigen::Vector2d& tau_nm, double duration_sec, int substeps,
                         JointState* s);

}  // namespace mrvs::arm
