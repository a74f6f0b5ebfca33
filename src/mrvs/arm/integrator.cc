#include "mrvs/arm/integrator.h"

namespace mrvs::arm {

void IntegrateHeldTorque(const ArmModel& model, const Eigen::Vector2d& tau, double duration_sec, int substeps,
                         JointState* s) {
  const double h = duration_sec / substeps;
  Eigen::Vector2d q = s->q_rad, w = s->qd_rad_per_sec;
  for (int i = 0; i < substeps; ++i) {
    // Only q2 enters the dynamics (q1 is cyclic).
    const Eigen::Vector2d k1q = w;
    const Eigen::Vector2d k1w = model.Acceleration(q(1), w, tau);
    const Eigen::Vector2d w2 = w + 0.5 * h * k1w;
    const Eigen::Vector2d k2w = model.Acceleration(q(1) + 0.5 * h * k1q(1), w2, tau);
    const Eigen::Vector2d w3 = w + 0.5 * h * k2w;
    const Eigen::Vector2d k3w = model.Acceleration(q(1) + 0.5 * h * w2(1), w3, tau);
    const Eigen::Vector2d w4 = w + h * k3w;
    const Eigen::Vector2d k4w = model.Acceleration(q(1) + h * w3(1), w4, tau);
    q += (h / 6.0) * (k1q + 2.0 * w2 + 2.0 * w3 + w4);
    w += (h / 6.0) * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
  }
  s->q_rad = q;
  s->qd_rad_per_sec = w;
}

}  // namespace mrvs::arm
