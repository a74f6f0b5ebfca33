// Eqs (4)-(7) against an independent fine-step simulation of the continuous plant under the same held
// inputs, and N = 1 against the ordinary zero-order-hold discretisation.
#include "mrvs/control/lifting.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "mrvs/common/error.h"
#include "mrvs/control/disturbance.h"
#include "mrvs/control/linalg.h"
#include "mrvs/control/visual_axis.h"

namespace mrvs::control {
namespace {

// Classical RK4 on dx/dt = A x + b u with u constant over the step.
Eigen::VectorXd Rk4(const ContinuousSystem& s, Eigen::VectorXd x, double u, double duration, int steps) {
  const double h = duration / steps;
  for (int k = 0; k < steps; ++k) {
    auto f = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return s.A * v + s.b * u; };
    const Eigen::VectorXd k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

// Simulates from x0 with u_j held on [mu_{j-1}, mu_j) Ty up to t = f Ty (RK4, steps proportional to
// the time covered, every breakpoint hit exactly).
Eigen::VectorXd SimulateTo(const ContinuousSystem& s, const MultirateTiming& t, const Eigen::VectorXd& x0,
                           const Eigen::VectorXd& u, double f) {
  Eigen::VectorXd x = x0;
  const double Ty = t.output_period_sec;
  for (int j = 1; j <= t.N(); ++j) {
    const double a = t.mu[j - 1], b = std::min(t.mu[j], f);
    if (b <= a) break;
    x = Rk4(s, x, u[j - 1], (b - a) * Ty, std::max(1, static_cast<int>(std::lround((b - a) * 4000))));
  }
  return x;
}

// A 5-state test plant: the visual axis augmented with a constant and one harmonic (so the exponential
// has oscillatory and integrating modes).
ContinuousSystem TestPlant() {
  PlantParams p;
  DisturbanceModel d;
  d.constant = true;
  d.harmonics = {3};
  return Augment(AxisErrorSystem(p), d);
}

TEST(Lifting, MatchesFineStepSimulationWithNonUniformTimings) {
  const ContinuousSystem plant = TestPlant();
  MultirateTiming t;
  t.output_period_sec = 0.04;
  t.mu = {0.0, 0.15, 0.45, 0.7, 1.0};
  t.nu = {0.3, 0.7, 1.0};  // nu_2 = 0.7 coincides with mu_3: the b~_kj case nu_k <= mu_j
  const LiftedSystem L = Lift(plant, t);
  ASSERT_EQ(L.B.cols(), 4);
  ASSERT_EQ(L.A_tilde.size(), 3u);
  Eigen::VectorXd x0(5), u(4);
  x0 << 0.03, -0.4, 0.2, 0.5, -1.5;
  u << 0.7, -0.2, 0.45, 1.1;
  // RK4 with >= 4000 steps per Ty: global error ~ (h lambda)^4 ~ (1e-5 * 60)^4, far below the 1e-11
  // tolerance, which covers the round-off of ~16000 RK4 steps.
  const Eigen::VectorXd x1 = SimulateTo(plant, t, x0, u, 1.0);
  EXPECT_LT((L.A * x0 + L.B * u - x1).norm(), 1e-11 * (1 + x1.norm()));
  for (int k = 0; k < t.M(); ++k) {
    const Eigen::VectorXd xk = SimulateTo(plant, t, x0, u, t.nu[k]);
    EXPECT_LT((L.A_tilde[k] * x0 + L.B_tilde[k] * u - xk).norm(), 1e-11 * (1 + xk.norm())) << "k = " << k + 1;
  }
  // nu_M = 1: the last intersample block is the lifted model itself.
  EXPECT_LT((L.A_tilde.back() - L.A).norm(), 1e-15);
  EXPECT_LT((L.B_tilde.back() - L.B).norm(), 1e-15);
  // Third case of b~_kj: inputs that start at or after nu_k have no effect yet (exactly zero).
  EXPECT_EQ(L.B_tilde[0].col(2).norm(), 0.0);  // mu_2 = 0.45 >= nu_1 = 0.3
  EXPECT_EQ(L.B_tilde[0].col(3).norm(), 0.0);
  EXPECT_EQ(L.B_tilde[1].col(3).norm(), 0.0);  // mu_3 = 0.7 >= nu_2 = 0.7
}

TEST(Lifting, SingleRateIsTheZeroOrderHoldDiscretisation) {
  PlantParams p;
  p.kp = 400.0;
  p.kd = 25.0;
  const ContinuousSystem plant = AxisPlant(p);
  const double Ty = 0.04;
  const LiftedSystem L = Lift(plant, MultirateTiming::SingleRate(Ty));
  // ZOH: A_d = e^{A Ty}, b_d = A^{-1} (e^{A Ty} - I) b (A is invertible: det A = kp).
  const Eigen::MatrixXd Ad = ExpWithInputIntegral(plant.A, plant.b, Ty).Phi;
  const Eigen::VectorXd bd = plant.A.inverse() * (Ad - Eigen::MatrixXd::Identity(2, 2)) * plant.b;
  // Two independent exact formulas: agreement to round-off, relative (the closed form loses a few digits
  // in e^{A Ty} - I).
  EXPECT_LT((L.A - Ad).norm(), 1e-15);
  EXPECT_LT((L.B.col(0) - bd).norm(), 1e-13 * bd.norm());
  EXPECT_EQ(L.B.cols(), 1);
}

TEST(Lifting, UniformTimingsAndTheScenario) {
  const MultirateTiming u = MultirateTiming::Uniform(0.04, 4, 2);
  EXPECT_EQ(u.mu, (std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0}));
  EXPECT_EQ(u.nu, (std::vector<double>{0.5, 1.0}));
  TimingParams tp;
  tp.mu = {0.2, 0.5, 0.9};
  tp.nu = {0.4};
  const MultirateTiming t = MultirateTiming::FromParams(tp, 2);
  EXPECT_EQ(t.mu, (std::vector<double>{0.0, 0.2, 0.5, 0.9, 1.0}));
  EXPECT_EQ(t.nu, (std::vector<double>{0.4, 1.0}));
}

std::string LiftError(const MultirateTiming& t) {
  try {
    Lift(TestPlant(), t);
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

TEST(Lifting, BadTimingsAreUserErrors) {
  MultirateTiming t = MultirateTiming::Uniform(0.04, 4, 2);
  t.mu = {0.0, 0.5, 0.25, 0.75, 1.0};
  EXPECT_EQ(LiftError(t), "the input timings mu = [0, 0.5, 0.25, 0.75, 1] must be strictly increasing (eq (1))");
  t = MultirateTiming::Uniform(0.04, 4, 2);
  t.nu = {0.5, 0.9};
  EXPECT_EQ(LiftError(t), "the state timings nu = [0.5, 0.9] must satisfy 0 < nu_1 and nu_M = 1 (eq (2))");
}

}  // namespace
}  // namespace mrvs::control
