#include "mrvs/control/lifting.h"

#include <cmath>

#include <fmt/core.h>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"
#include "mrvs/control/linalg.h"
#include "mrvs/control/run_timing.h"

namespace mrvs::control {

MultirateTiming MultirateTiming::Uniform(double output_period_sec, int N, int M) {
  MultirateTiming t;
  t.output_period_sec = output_period_sec;
  for (int j = 0; j <= N; ++j) t.mu.push_back(static_cast<double>(j) / N);
  for (int k = 1; k <= M; ++k) t.nu.push_back(static_cast<double>(k) / M);
  return t;
}

MultirateTiming MultirateTiming::FromParams(const TimingParams& params, int plant_order) {
  const RunTiming r = RunTiming::Frame(params, ControllerType::kMultirate, plant_order);
  MultirateTiming t;
  t.output_period_sec = r.output_period_sec;
  t.mu = r.mu;
  t.nu = r.nu;
  t.Validate();
  return t;
}

MultirateTiming MultirateTiming::SingleRate(double output_period_sec) { return Uniform(output_period_sec, 1, 1); }

void MultirateTiming::Validate() const {
  if (!(output_period_sec > 0.0))
    throw UserError(fmt::format("the output period Ty = {} s must be positive", FormatDouble(output_period_sec)));
  if (N() < 1 || mu.front() != 0.0 || mu.back() != 1.0)
    throw UserError(
        fmt::format("the input timings mu = {} must run from mu_0 = 0 to mu_N = 1 (eq (1))", FormatList(mu)));
  for (size_t j = 1; j < mu.size(); ++j)
    if (!(mu[j] > mu[j - 1]))
      throw UserError(fmt::format("the input timings mu = {} must be strictly increasing (eq (1))", FormatList(mu)));
  if (M() < 1 || !(nu.front() > 0.0) || nu.back() != 1.0)
    throw UserError(
        fmt::format("the state timings nu = {} must satisfy 0 < nu_1 and nu_M = 1 (eq (2))", FormatList(nu)));
  for (size_t k = 1; k < nu.size(); ++k)
    if (!(nu[k] > nu[k - 1]))
      throw UserError(fmt::format("the state timings nu = {} must be strictly increasing (eq (2))", FormatList(nu)));
}

LiftedSystem Lift(const ContinuousSystem& plant, const MultirateTiming& timing) {
  timing.Validate();
  const Eigen::Index n = plant.A.rows();
  MRVS_CHECK(plant.A.cols() == n && plant.b.size() == n && plant.c.size() == n, "Lift: plant shapes");
  const double Ty = timing.output_period_sec;
  const int N = timing.N(), M = timing.M();
  // Gamma(f Ty) = int_0^{f Ty} e^{A_c tau} b_c dtau; Gamma(0) = 0.
  auto gamma = [&](double fraction) -> Eigen::VectorXd {
    if (fraction <= 0.0) return Eigen::VectorXd::Zero(n);
    return ExpWithInputIntegral(plant.A, plant.b, fraction * Ty).Gamma.col(0);
  };
  LiftedSystem s;
  s.A = ExpWithInputIntegral(plant.A, plant.b, Ty).Phi;
  s.C = plant.c;
  s.B.resize(n, N);
  for (int j = 1; j <= N; ++j) s.B.col(j - 1) = gamma(1.0 - timing.mu[j - 1]) - gamma(1.0 - timing.mu[j]);
  for (int k = 1; k <= M; ++k) {
    const double nu = timing.nu[k - 1];
    s.A_tilde.push_back(ExpWithInputIntegral(plant.A, plant.b, nu * Ty).Phi);
    Eigen::MatrixXd Bk = Eigen::MatrixXd::Zero(n, N);
    for (int j = 1; j <= N; ++j) {
      const double mu_prev = timing.mu[j - 1], mu_j = timing.mu[j];
      if (mu_j < nu)
        Bk.col(j - 1) = gamma(nu - mu_prev) - gamma(nu - mu_j);
      else if (mu_prev < nu)
        Bk.col(j - 1) = gamma(nu - mu_prev);
      // nu <= mu_{j-1}: the input has not started yet, b~_kj = 0.
    }
    s.B_tilde.push_back(Bk);
  }
  return s;
}

}  // namespace mrvs::control
