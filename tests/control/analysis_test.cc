// The exact closed-loop analysis: the simulation against a fine-step integration, perfect rejection at
// the points the design promises (and only there), delay, the frequency responses against time-domain
// runs, and E_R(k) of eq (28) against an independent steady-state computation.
#include "mrvs/control/analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include <Eigen/QR>

#include "mrvs/control/visual_axis.h"

namespace mrvs::control {
namespace {

const PlantParams kPlant;
constexpr double kW0 = 2.0 * M_PI;  // T0 = 1 s
constexpr double kTy = 0.04;

// A target with a constant and the harmonics 1, 3, 5 (the modelled ones).
AxisTarget Harmonic135() {
  return {[](double t) {
            return 0.3 + 0.05 * std::sin(kW0 * t + 0.3) + 0.02 * std::sin(3 * kW0 * t - 1.0) +
                   0.01 * std::sin(5 * kW0 * t + 2.0);
          },
          [](double t) {
            return 0.05 * kW0 * std::cos(kW0 * t + 0.3) + 0.06 * kW0 * std::cos(3 * kW0 * t - 1.0) +
                   0.05 * kW0 * std::cos(5 * kW0 * t + 2.0);
          }};
}

std::unique_ptr<Controller> Make(ControllerType type, double delay_sec = 0.0, double switch_sec = 0.5) {
  TimingParams t;
  t.measurement_delay_sec = delay_sec;
  ControllerParams c;
  c.type = type;
  c.switch_time_sec = switch_sec;
  return MakeController(DesignController(kPlant, t, c));
}

TEST(AxisSimulation, IsExactBetweenInputChanges) {
  auto ctrl = Make(ControllerType::kMultirateFeedbackRepetitive);
  AxisSimulation sim(kPlant, Harmonic135(), 0.25);
  sim.Run(ctrl.get(), 2.0);
  // Independent: RK4 of eq (26) with the recorded held inputs, 100 steps per 10 ms slot.
  Eigen::Vector2d x(0.25, 0.0);
  const double h = 1e-4;
  double max_diff = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * h;
    const double u = sim.InputAt(t + 0.5 * h);
    auto f = [&](const Eigen::Vector2d& v) { return Eigen::Vector2d(v[1], kPlant.kp * (u - v[0]) - kPlant.kd * v[1]); };
    const Eigen::Vector2d k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    if ((k + 1) % 37 == 0) max_diff = std::max(max_diff, (sim.PlantState((k + 1) * h) - x).norm());
  }
  // RK4 error per step ~ (h * 60)^5 / 120 ~ 1e-13 relative, 2e4 steps: 1e-9 m covers it.
  EXPECT_LT(max_diff, 1e-9);
  EXPECT_GT(sim.PlantState(1.0).norm(), 0.1);  // the plant really moved
}

// Position and velocity error at the points t = i Ty + nu_k Ty of the frames in [t0, t1), and the
// largest position error between them (at the input changes t = i Ty + mu_j Ty, j odd).
struct Rejection {
  double max_e_at_points = 0.0, max_v_at_points = 0.0, max_e_between = 0.0, max_v_at_samples = 0.0;
};
Rejection Measure(const AxisSimulation& sim, const std::vector<double>& nu, double t0, double t1) {
  Rejection r;
  for (int i = static_cast<int>(t0 / kTy); (i + 1) * kTy <= t1 + 1e-9; ++i) {
    for (double v : nu) {
      const double t = (i + v) * kTy;
      r.max_e_at_points = std::max(r.max_e_at_points, std::fabs(sim.Error(t)));
      r.max_v_at_points = std::max(r.max_v_at_points, std::fabs(sim.ErrorVelocity(t)));
    }
    r.max_v_at_samples = std::max(r.max_v_at_samples, std::fabs(sim.ErrorVelocity(i * kTy)));
    for (double m : {0.25, 0.75}) r.max_e_between = std::max(r.max_e_between, std::fabs(sim.Error((i + m) * kTy)));
  }
  return r;
}

TEST(PerfectRejection, MultirateZeroesPositionAndVelocityAtTheMIntersamplePoints) {
  for (ControllerType type :
       {ControllerType::kMultirateFeedbackRepetitive, ControllerType::kMultirateFeedforwardRepetitive}) {
    SCOPED_TRACE(ControllerTypeName(type));
    // Feedforward: switch at 2 s so the latched estimate has converged to round-off.
    auto ctrl = Make(type, 0.0, 2.0);
    AxisSimulation sim(kPlant, Harmonic135(), 0.25);
    sim.Run(ctrl.get(), 8.0);
    const Rejection r = Measure(sim, {0.5, 1.0}, 6.0, 8.0);
    // Round-off: positions of 0.3 m carry 1e-16 relative error through ~200 frames; velocities (m/s)
    // come from products with entries up to kp = 900.
    EXPECT_LT(r.max_e_at_points, 1e-12);
    EXPECT_LT(r.max_v_at_points, 1e-10);
    // ... while between the points the error is not zero (a few micrometres here).
    EXPECT_GT(r.max_e_between, 1e-7);
  }
}

TEST(PerfectRejection, SingleRateZeroesOnlyThePositionAtTheSamplingInstants) {
  auto ctrl = Make(ControllerType::kSingleRate);
  AxisSimulation sim(kPlant, Harmonic135(), 0.25);
  sim.Run(ctrl.get(), 8.0);
  const Rejection at_samples = Measure(sim, {1.0}, 6.0, 8.0);
  EXPECT_LT(at_samples.max_e_at_points, 1e-12);  // e(i Ty) = 0, round-off as above
  EXPECT_GT(at_samples.max_v_at_points, 1e-3);   // but not the velocity
  const Rejection at_half = Measure(sim, {0.5}, 6.0, 8.0);
  EXPECT_GT(at_half.max_e_at_points, 1e-5);  // nor the error at Ty / 2
}

TEST(PerfectRejection, DelayKeepsTheSteadyState) {
  // With the target inside the disturbance model the steady state is u = F_d x_d (Gamma x_d), which the
  // delay does not change. (A target outside the model, e.g. harmonics for `multirate`, leaves a steady
  // error shaped by S, and S does change with the delay.)
  for (ControllerType type : {ControllerType::kMultirateFeedbackRepetitive, ControllerType::kSingleRate,
                              ControllerType::kMultirateFeedforwardRepetitive}) {
    SCOPED_TRACE(ControllerTypeName(type));
    std::vector<std::vector<double>> traces;
    for (double delay : {0.0, kTy / 4, kTy}) {
      auto ctrl = Make(type, delay, 3.0);
      AxisSimulation sim(kPlant, Harmonic135(), 0.25);
      sim.Run(ctrl.get(), 10.0);
      std::vector<double> e;
      for (int k = 0; k <= 1000; ++k) e.push_back(sim.Error(9.0 + 1e-3 * k));
      traces.push_back(e);
    }
    double max_diff = 0.0, max_e = 0.0;
    for (size_t k = 0; k < traces[0].size(); ++k) {
      max_e = std::max(max_e, std::fabs(traces[0][k]));
      for (int d = 1; d < 3; ++d) max_diff = std::max(max_diff, std::fabs(traces[d][k] - traces[0][k]));
    }
    // The steady state is the same trajectory to round-off (transients have decayed below 1e-15 by 9 s).
    EXPECT_LT(max_diff, 1e-12);
    EXPECT_GT(max_e, 1e-7);  // a non-trivial trajectory (the multirate controller leaves micrometres)
  }
}

TEST(AxisSimulation, SquaredErrorIntegralIsExact) {
  auto ctrl = Make(ControllerType::kMultirateFeedbackRepetitive);
  AxisSimulation sim(kPlant, Harmonic135(), 0.25);
  sim.Run(ctrl.get(), 3.0);
  const double gl8 = sim.SquaredErrorIntegral(0.5, 2.5);
  sim.quadrature_points = 16;
  const double gl16 = sim.SquaredErrorIntegral(0.5, 2.5);
  // Independent: composite Simpson on the exact pointwise error, 2000 panels per 10 ms slot (error
  // ~ h^4 f'''' ~ 1e-13 relative), summed slot by slot so every kink of the input is a panel end.
  double simpson = 0.0;
  for (int s = 50; s < 250; ++s) {
    const int n = 2000;
    const double a = s * 0.01, h = 0.01 / n;
    double sum = 0.0;
    for (int k = 0; k <= n; ++k) {
      const double e = sim.Error(a + k * h);
      sum += (k == 0 || k == n ? 1.0 : (k % 2 ? 4.0 : 2.0)) * e * e;
    }
    simpson += sum * h / 3.0;
  }
  EXPECT_NEAR(gl8 / simpson, 1.0, 1e-9);
  EXPECT_NEAR(gl8 / gl16, 1.0, 1e-13);  // 8 nodes per slot are already exact to round-off
}

// --- Frequency responses --------------------------------------------------------------------------

TEST(FrequencyResponse, FeedbackRepetitiveHasTheInternalModel) {
  TimingParams t;
  ControllerParams c;
  c.type = ControllerType::kMultirateFeedbackRepetitive;
  const LiftedLoop loop = CloseLoop(kPlant, DesignController(kPlant, t, c));
  for (int k : {1, 3, 5}) {
    // |S| at k w0 is round-off: the loop's zeros are the disturbance modes e^{+-j k w0 Ty}.
    EXPECT_LT(std::abs(EvaluateLoop(loop, k * 1.0).S), 1e-11) << "k = " << k;
  }
  EXPECT_GT(std::abs(EvaluateLoop(loop, 2.0).S), 0.1);
  EXPECT_LT(std::abs(EvaluateLoop(loop, 0.0).S), 1e-12);  // the constant
}

TEST(FrequencyResponse, SPlusTIsOneAndFeedforwardIsC2) {
  TimingParams t;
  ControllerParams c;
  c.type = ControllerType::kMultirateFeedforwardRepetitive;
  const ControllerDesign ff = DesignController(kPlant, t, c);
  c.type = ControllerType::kMultirate;  // C2 designed on its own
  const ControllerDesign c2 = DesignController(kPlant, t, c);
  const LiftedLoop lf = CloseLoop(kPlant, ff), l2 = CloseLoop(kPlant, c2);
  for (double f : {0.05, 0.5, 1.0, 2.7, 5.0, 9.3, 12.5}) {
    const FrequencyPoint a = EvaluateLoop(lf, f), b = EvaluateLoop(l2, f);
    // T is computed from the plant output, not as 1 - S: the sum is 1 to round-off.
    EXPECT_LT(std::abs(a.S + a.T - 1.0), 1e-12) << f;
    EXPECT_LT(std::abs(a.S - b.S), 1e-12) << f;
  }
}

// Steady-state sampled error for X_o(t) = sin(w (t - t_on)) from t_on on (0 before), fitted as
// e[i] = Re(S) sin(w t') + Im(S) cos(w t') over the frames after t_fit.
std::complex<double> MeasuredS(Controller* ctrl, double f_hz, double t_on, double t_fit, double t_end) {
  const double w = 2.0 * M_PI * f_hz;
  AxisTarget target{[=](double t) { return t < t_on ? 0.0 : std::sin(w * (t - t_on)); },
                    [=](double t) { return t < t_on ? 0.0 : w * std::cos(w * (t - t_on)); }};
  AxisSimulation sim(kPlant, target, 0.0);
  sim.Run(ctrl, t_end);
  const std::vector<double>& y = sim.measurements();
  const int i0 = static_cast<int>(std::ceil(t_fit / kTy));
  Eigen::MatrixXd A(static_cast<int>(y.size()) - i0, 2);
  Eigen::VectorXd b(A.rows());
  for (int i = i0; i < static_cast<int>(y.size()); ++i) {
    const double tp = i * kTy - t_on;
    A(i - i0, 0) = std::sin(w * tp);
    A(i - i0, 1) = std::cos(w * tp);
    b[i - i0] = y[i];
  }
  const Eigen::Vector2d ab = A.colPivHouseholderQr().solve(b);
  return {ab[0], ab[1]};
}

TEST(FrequencyResponse, MatchesTheTimeDomainLoop) {
  for (ControllerType type : {ControllerType::kMultirateFeedbackRepetitive, ControllerType::kSingleRate,
                              ControllerType::kMultirateFeedforwardRepetitive, ControllerType::kMultirate}) {
    SCOPED_TRACE(ControllerTypeName(type));
    TimingParams t;
    ControllerParams c;
    c.type = type;
    const ControllerDesign d = DesignController(kPlant, t, c);
    const LiftedLoop loop = CloseLoop(kPlant, d);
    for (double f : {0.7, 2.3, 7.1}) {
      auto ctrl = MakeController(d);
      // The target starts after the feedforward switch (0.5 s), so the latched estimate is zero and the
      // loop is C2's; the transient has decayed (< 1e-15) by 4 s.
      const std::complex<double> s = MeasuredS(ctrl.get(), f, 1.0, 4.0, 14.0);
      // Least squares on exact samples: agreement to round-off of the fit (1e-10).
      EXPECT_LT(std::abs(s - EvaluateLoop(loop, f).S), 1e-10) << "f = " << f;
    }
  }
}

// --- Error ratio, eq (28) -------------------------------------------------------------------------

ControllerDesign DesignFor(ControllerType type, int k, double reg, double obs) {
  TimingParams t;
  ControllerParams c;
  c.type = type;
  c.harmonics = {k};
  c.regulator_poles_rad_per_sec = {reg};
  c.observer_poles_rad_per_sec = {obs};
  return DesignController(kPlant, t, c);
}

double Er(ControllerType type, int k, double reg = -20.0, double obs = -40.0) {
  auto ctrl = MakeController(DesignFor(type, k, reg, obs));
  return ErrorRatio(kPlant, ctrl.get(), k * kW0, 2.0, k * 1.0);
}

// E_R from the designed steady state alone, without controller, observer or simulation: in steady state
// the error state at i Ty is eps = Pi x_d (0 for multirate) and u[i] = Gamma x_d (F_d x_d for multirate),
// with x_d = [0, d, d'] for X_o = sin(w t), d = Im(P^{-1}(jw) e^{jwt}) (visual_axis.h). Each frame of the
// error system (8) is integrated by RK4 together with int e^2 dt.
double SteadyStateEr(const ObserverFeedbackDesign& d, double w, double t_s, double window) {
  const std::complex<double> pinv = InversePlantResponse(kPlant, w);
  const double Ty = d.timing.output_period_sec;
  const int frames = static_cast<int>(std::lround(window / Ty));
  const int steps_per_slot = 400;
  double e2 = 0.0;
  for (int i = 0; i < frames; ++i) {
    const double ti = t_s + i * Ty;
    const std::complex<double> ph = pinv * std::exp(std::complex<double>(0.0, w * ti));
    Eigen::VectorXd xd(3);
    xd << 0.0, ph.imag(), (std::complex<double>(0.0, w) * ph).imag();
    Eigen::VectorXd u = d.single_rate ? Eigen::VectorXd(d.Gamma * xd) : Eigen::VectorXd(d.F_d * xd);
    Eigen::Vector2d eps = d.single_rate ? Eigen::Vector2d(d.Pi * xd) : Eigen::Vector2d::Zero();
    for (int j = 0; j < d.N(); ++j) {
      const double a = ti + d.timing.mu[j] * Ty, h = (d.timing.mu[j + 1] - d.timing.mu[j]) * Ty / steps_per_slot;
      auto f = [&](double t, const Eigen::Vector3d& s) {
        const double dist = (pinv * std::exp(std::complex<double>(0.0, w * t))).imag();
        const double acc = -kPlant.kp * s[0] - kPlant.kd * s[1] - kPlant.kp * (u[j] - dist);
        return Eigen::Vector3d(s[1], acc, s[0] * s[0]);
      };
      Eigen::Vector3d s(eps[0], eps[1], 0.0);
      for (int k = 0; k < steps_per_slot; ++k) {
        const double t = a + k * h;
        const Eigen::Vector3d k1 = f(t, s), k2 = f(t + h / 2, s + h / 2 * k1), k3 = f(t + h / 2, s + h / 2 * k2),
                              k4 = f(t + h, s + h * k3);
        s += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      }
      eps = s.head(2);
      e2 += s[2];
    }
  }
  return std::sqrt(e2 / (0.5 * window));  // int sin^2 over whole periods = window / 2
}

TEST(ErrorRatio, MultirateIsBelowSingleRateForEveryOrder) {
  for (int k = 1; k <= 12; ++k) {
    const double mr = Er(ControllerType::kMultirateFeedbackRepetitive, k);
    const double sr = Er(ControllerType::kSingleRate, k);
    EXPECT_LT(mr, sr) << "k = " << k;
    EXPECT_GT(mr, 0.0);
  }
}

TEST(ErrorRatio, SteadyStateDoesNotDependOnThePoles) {
  for (ControllerType type : {ControllerType::kMultirateFeedbackRepetitive, ControllerType::kSingleRate}) {
    for (int k : {1, 6, 12}) {
      const double a = Er(type, k, -20.0, -40.0), b = Er(type, k, -35.0, -70.0), c = Er(type, k, -15.0, -30.0);
      // u = F_d x_d (Gamma x_d) in steady state, whatever the poles; by t_s = 2 s the slowest transient
      // (-15 rad/s, a double pole) is below 1e-11 relative.
      EXPECT_NEAR(b / a, 1.0, 1e-9) << ControllerTypeName(type) << " k = " << k;
      EXPECT_NEAR(c / a, 1.0, 1e-9) << ControllerTypeName(type) << " k = " << k;
    }
  }
}

TEST(ErrorRatio, MatchesTheIndependentSteadyStateComputation) {
  for (ControllerType type : {ControllerType::kMultirateFeedbackRepetitive, ControllerType::kSingleRate}) {
    for (int k : {1, 5, 11}) {
      const ObserverFeedbackDesign d = *DesignFor(type, k, -20.0, -40.0).feedback;
      const double sim = Er(type, k);
      const double ss = SteadyStateEr(d, k * kW0, 2.0, k * 1.0);
      // RK4 with 400 steps per 10 ms (single rate: per 40 ms): relative error below 1e-8.
      EXPECT_NEAR(sim / ss, 1.0, 1e-8) << ControllerTypeName(type) << " k = " << k;
    }
  }
}

}  // namespace
}  // namespace mrvs::control
