#include "mrvs/control/visual_axis.h"

#include <complex>
#include <string>

#include <Eigen/Eigenvalues>
#include <fmt/core.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/common/sampled_pd_loop.h"

namespace mrvs::control {

namespace {

// The arm's digital workspace loop per axis, exactly at its samples (common/sampled_pd_loop.h):
//   s[k+1] = A_d s[k] + b_d r[k].
// Its continuous equivalent (A_c, b_c) is the continuous system whose zero-order-hold discretisation at h
// is exactly (A_d, b_d): A_c = log(A_d) / h and b_c = (A_d - I)^-1 A_c b_d. Every input of the visual loop
// is held for whole multiples of h and every rejection point lies on the h grid, so the lifting of this
// continuous equivalent is the exact lifting of the sampled loop; the disturbance models of eq (24)
// still span the target's sampled motion (a sampled sinusoid is the output of the plant driven by a
// sinusoid of the same frequency).
ContinuousSystem SampledInnerLoopEquivalent(const PlantParams& params) {
  const double h = params.inner_loop_period_sec;
  const SampledPdLoop loop = SampledPdLoopOf(params.kp, params.kd, h);
  const Eigen::Matrix2d& Ad = loop.A;
  const Eigen::Vector2d& bd = loop.b;
  const Eigen::EigenSolver<Eigen::Matrix2d> eig(Ad);
  for (int i = 0; i < 2; ++i) {
    const std::complex<double> z = eig.eigenvalues()[i];
    if (std::abs(z.imag()) < 1e-12 && z.real() <= 0.0)
      throw UserError(
          fmt::format("model = sampled_inner_loop: the arm loop's sampled pole {:f} has no continuous equivalent "
                      "(kp, kd too large for inner_loop_period_sec = {})",
                      z.real(), FormatDouble(h)));
  }
  const Eigen::Matrix2d Ac = Ad.log() / h;
  const Eigen::Vector2d bc = (Ad - Eigen::Matrix2d::Identity()).partialPivLu().solve(Ac * bd);
  ContinuousSystem s;
  s.A = Ac;
  s.b = bc;
  s.c.resize(2);
  s.c << 1.0, 0.0;
  return s;
}

}  // namespace

ContinuousSystem AxisPlant(const PlantParams& params) {
  ParamError e;
  if (!params.IsValid(&e)) throw UserError(e.Message());
  if (params.model == "sampled_inner_loop") return SampledInnerLoopEquivalent(params);
  ContinuousSystem s;  // "continuous"
  s.A.resize(2, 2);
  s.A << 0.0, 1.0, -params.kp, -params.kd;
  s.b.resize(2);
  s.b << 0.0, params.kp;
  s.c.resize(2);
  s.c << 1.0, 0.0;
  return s;
}

ContinuousSystem AxisErrorSystem(const PlantParams& params) {
  ContinuousSystem s = AxisPlant(params);
  s.b = -s.b;  // e = X_o - X_c: the command acts on the error with the opposite sign
  return s;
}

double EquivalentInputDisturbance(const PlantParams& params, double x_o, double v_o, double a_o) {
  return (a_o + params.kd * v_o + params.kp * x_o) / params.kp;
}

std::complex<double> InversePlantResponse(const PlantParams& params, double w) {
  return std::complex<double>(params.kp - w * w, params.kd * w) / params.kp;
}

}  // namespace mrvs::control
