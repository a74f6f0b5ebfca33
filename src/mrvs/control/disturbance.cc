#include "mrvs/control/disturbance.h"

#include <cmath>

namespace mrvs::control {

double DisturbanceModel::omega0_rad_per_sec() const { return 2.0 * M_PI / base_period_sec; }

Eigen::MatrixXd DisturbanceModel::A() const {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(order(), order());
  for (size_t h = 0; h < harmonics.size(); ++h) {
    const int o = HarmonicOffset(static_cast<int>(h));
    const double w = harmonics[h] * omega0_rad_per_sec();
    A(o, o + 1) = 1.0;
    A(o + 1, o) = -w * w;
  }
  return A;
}

Eigen::RowVectorXd DisturbanceModel::c() const {
  Eigen::RowVectorXd c = Eigen::RowVectorXd::Zero(order());
  if (constant) c[0] = 1.0;
  for (size_t h = 0; h < harmonics.size(); ++h) c[HarmonicOffset(static_cast<int>(h))] = 1.0;
  return c;
}

bool DisturbanceModel::IsValid(double output_period_sec, ParamError* error) const {
  return CheckPositive(error, "base_period_sec", base_period_sec) && HarmonicOrdersAreValid(harmonics, error) &&
         HarmonicsBelowNyquist(harmonics, base_period_sec, output_period_sec, error);
}

ContinuousSystem Augment(const ContinuousSystem& plant, const DisturbanceModel& model) {
  const int np = plant.order(), nd = model.order();
  ContinuousSystem s;
  s.A = Eigen::MatrixXd::Zero(np + nd, np + nd);
  s.A.topLeftCorner(np, np) = plant.A;
  s.A.topRightCorner(np, nd) = -plant.b * model.c();
  s.A.bottomRightCorner(nd, nd) = model.A();
  s.b = Eigen::VectorXd::Zero(np + nd);
  s.b.head(np) = plant.b;
  s.c = Eigen::RowVectorXd::Zero(np + nd);
  s.c.head(np) = plant.c;
  return s;
}

}  // namespace mrvs::control
