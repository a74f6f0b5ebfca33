// The feedforward controller's disturbance estimator: the minimum-variance (Kalman, no process noise)
// estimate against the Gopinath observer under image noise on the exact linear model, the noise-free
// perfect rejection with the paper's early switch, missing frames before the switch, and the design's
// observability check.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <Eigen/QR>

#include "mrvs/common/error.h"
#include "mrvs/control/analysis.h"
#include "mrvs/control/controller.h"
#include "mrvs/control/lifting.h"
#include "mrvs/control/linalg.h"
#include "mrvs/control/visual_axis.h"

namespace mrvs::control {
namespace {

const PlantParams kPlant;
constexpr double kW0 = 2.0 * M_PI;  // T0 = 1 s
constexpr double kTy = 0.04;
constexpr double kNoiseStdM = 15e-6;  // sub-pixel feature error of the real pipeline

double Target(double t) {
  return 0.3 + 0.05 * std::sin(kW0 * t + 0.3) + 0.02 * std::sin(3 * kW0 * t - 1.0) + 0.01 * std::sin(5 * kW0 * t + 2.0);
}
double TargetVelocity(double t) {
  return 0.05 * kW0 * std::cos(kW0 * t + 0.3) + 0.06 * kW0 * std::cos(3 * kW0 * t - 1.0) +
         0.05 * kW0 * std::cos(5 * kW0 * t + 2.0);
}

DisturbanceModel Model135() {
  DisturbanceModel m;
  m.constant = true;
  m.harmonics = {1, 3, 5};
  m.base_period_sec = 1.0;
  return m;
}

FeedforwardDesign Design(EstimatorKind kind, double delay_sec = 0.0, double switch_sec = 0.5) {
  TimingParams t;
  t.measurement_delay_sec = delay_sec;
  DesignOptions o;
  o.regulator_poles_rad_per_sec = {-20.0};
  o.observer_poles_rad_per_sec = {-40.0};
  o.delay_sec = delay_sec;
  return DesignFeedforward(AxisErrorSystem(kPlant), Model135(), MultirateTiming::FromParams(t, 2), o, {-80.0},
                           switch_sec, kind);
}

// The exact loop (plant (26) in absolute coordinates, solved exactly over 1 ms sub-steps of each 10 ms
// slot) with seeded Gaussian noise of std `noise` added to y[i] for frames i >= first_noisy_frame.
// Returns the RMS error over the last second of `duration` s (1 ms samples of a smooth periodic error).
double SteadyRms(const FeedforwardDesign& f, double noise, unsigned seed, int first_noisy_frame = 0,
                 double duration = 4.0, std::vector<bool> missing = {}) {
  auto ctrl = MakeController(f);
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -kPlant.kp, -kPlant.kd;
  const Eigen::Vector2d b(0.0, kPlant.kp);
  const double h = 1e-3;
  const HeldInputResponse step = ExpWithInputIntegral(A, b, h);
  std::mt19937 gen(seed);
  std::normal_distribution<double> dist(0.0, noise);
  Eigen::Vector2d x(0.25, 0.0);  // at rest, operating point 0.25 m
  ctrl->Reset(0.25);
  const int N = ctrl->num_inputs();
  const int frames = static_cast<int>(std::lround(duration / kTy));
  const int sub = static_cast<int>(std::lround(kTy / N / h));
  double sum2 = 0.0;
  int count = 0;
  for (int i = 0; i < frames; ++i) {
    const double n = dist(gen);
    const double y = Target(i * kTy) - x[0] + (i >= first_noisy_frame ? n : 0.0);
    const bool valid = !(i < static_cast<int>(missing.size()) && missing[i]);
    ctrl->Step(y, valid);
    const Eigen::VectorXd u = ctrl->frame_inputs();
    for (int j = 0; j < N; ++j)
      for (int s = 0; s < sub; ++s) {
        const double t = i * kTy + (j * sub + s) * h;
        if (t >= duration - 1.0 - 1e-9) {
          const double e = Target(t) - x[0];
          sum2 += e * e;
          ++count;
        }
        x = step.Phi * x + step.Gamma * u[j];
      }
  }
  return std::sqrt(sum2 / count);
}

// RMS over seeds of the steady RMS error (the latched estimate's error is one random draw per run).
double NoisyRms(const FeedforwardDesign& f, int first_noisy_frame = 0) {
  double s2 = 0.0;
  constexpr int kSeeds = 8;
  for (int s = 0; s < kSeeds; ++s) {
    const double r = SteadyRms(f, kNoiseStdM, 1234u + static_cast<unsigned>(s), first_noisy_frame);
    s2 += r * r;
  }
  return std::sqrt(s2 / kSeeds);
}

TEST(FeedforwardEstimator, NoisyLatchIsNearTheNoiseFreeModel) {
  // The paper's switch t0 = 0.5 s (13 frames before it), y[i] with 15 um RMS Gaussian noise, eight seeds.
  const FeedforwardDesign kal = Design(EstimatorKind::kKalman);
  const FeedforwardDesign gop = Design(EstimatorKind::kGopinath);
  const double clean = SteadyRms(kal, 0.0, 1);
  // Noise-free the observer's latch is also nearly exact (its residual ||A^_e^13|| = 4e-4 shows: 5e-4).
  EXPECT_NEAR(SteadyRms(gop, 0.0, 1) / clean, 1.0, 2e-3);
  // The noise floor: noise only after the latch, which is then exact; what is left is C2's closed-loop
  // response to the noise, which no estimator before the switch can change.
  const double floor = NoisyRms(kal, kal.switch_frame + 1);
  const double noisy = NoisyRms(kal);
  const double noisy_gop = NoisyRms(gop);
  std::printf("steady RMS error [um]: noise-free %.2f, noise floor %.2f, Kalman %.2f, Gopinath %.1f\n", clean * 1e6,
              floor * 1e6, noisy * 1e6, noisy_gop * 1e6);
  // Measured: noise-free 10.3 um, floor 12.3 um, Kalman 34.1 um, Gopinath (-80 rad/s) 3120 um.
  EXPECT_LT(noisy, 3.0 * clean + floor);
  // The latched u_ff per unit noise is 6.2 (Kalman) against 985 (Gopinath); the error ratio is lower
  // because both carry the same noise-free error and floor. Measured 91.
  EXPECT_GT(noisy_gop / noisy, 50.0);
}

TEST(FeedforwardEstimator, InsensitiveToTheInitialCovariance) {
  const FeedforwardDesign kal = Design(EstimatorKind::kKalman);
  const double base = SteadyRms(kal, kNoiseStdM, 77);
  // P0 scaled by 1e4 (100 m prior spread) and by 1e-4 (1 cm, of the order of the target's motion):
  // measured relative changes 6e-4 and 6e-3.
  for (double scale : {1e-4, 1e4}) {
    SCOPED_TRACE(scale);
    FeedforwardDesign g = kal;
    g.kalman.P0 *= scale;
    EXPECT_LT(std::fabs(SteadyRms(g, kNoiseStdM, 77) / base - 1.0), 1e-2);
  }
}

TEST(FeedforwardEstimator, IsTheLeastSquaresEstimate) {
  // Without delay the latch is x^[i_s] from y[0..i_s]. The batch least-squares estimate of x[0] from
  // y[j] = C A^j x[0] (+ known input terms), propagated by A^{i_s}, has the noise gain
  // ||F_dh S_h A^{i_s} O^+||_F; the filter's gain must equal it (up to the prior's share, ~1e-8).
  const FeedforwardDesign kal = Design(EstimatorKind::kKalman);
  const LiftedSystem& L = kal.full_lifted;
  const int n = static_cast<int>(L.A.rows()), m = kal.switch_frame + 1;
  EXPECT_EQ(kal.kalman.measurements, m);
  Eigen::MatrixXd O(m, n), As = Eigen::MatrixXd::Identity(n, n);
  for (int j = 0; j < m; ++j) {
    O.row(j) = L.C * As;
    if (j + 1 < m) As = L.A * As;
  }
  const Eigen::MatrixXd pinv = O.completeOrthogonalDecomposition().pseudoInverse();
  const Eigen::MatrixXd G = As * pinv;
  const int nh = static_cast<int>(kal.F_dh.cols());
  const double want = (kal.F_dh * G.middleRows(kal.harmonic_offset, nh)).norm();
  EXPECT_NEAR(kal.estimator_noise_gain / want, 1.0, 1e-6);
  // ... and the filter's covariance is the estimate's: r ||F_dh S_h G||_F^2 = trace(F_dh P_hh F_dh^T).
  const Eigen::MatrixXd Phh = kal.kalman.P_switch.block(kal.harmonic_offset, kal.harmonic_offset, nh, nh);
  EXPECT_NEAR(kal.kalman.measurement_variance * want * want / (kal.F_dh * Phh * kal.F_dh.transpose()).trace(), 1.0,
              1e-6);
  EXPECT_LT(kal.estimator_residual, 1e-7);  // 9e-9 measured (limit kMaxEstimatorResidual = 1e-3)
}

TEST(FeedforwardEstimator, MissingFramesBeforeTheSwitchArePredictedOnly) {
  // Frames 3 and 7 missing: 12 frames still determine the 9 states, and noise-free the steady state is
  // the same.
  const FeedforwardDesign kal = Design(EstimatorKind::kKalman);
  std::vector<bool> miss(13, false);
  miss[3] = miss[7] = true;
  EXPECT_NEAR(SteadyRms(kal, 0.0, 1, 0, 4.0, miss) / SteadyRms(kal, 0.0, 1), 1.0, 1e-6);
}

TEST(FeedforwardEstimator, NoiseFreeRejectionWithTheEarlySwitch) {
  // t0 = 0.5 s (13 frames), noise-free: the latched estimate carries only the prior's share of the
  // initial error (residual 9e-9 times ~0.05 m) and round-off, so the rejection points are at rest to
  // 1e-9 m (measured 5e-11 m without delay, 3e-10 m with) and 1e-8 m/s.
  for (double delay : {0.0, kTy / 4, kTy}) {
    SCOPED_TRACE(delay);
    auto ctrl = MakeController(Design(EstimatorKind::kKalman, delay, 0.5));
    AxisSimulation sim(kPlant, {Target, TargetVelocity}, 0.25);
    sim.Run(ctrl.get(), 6.0);
    double max_e = 0.0, max_v = 0.0, max_between = 0.0;
    for (int i = 100; i < 150; ++i)
      for (double nu : {0.5, 1.0}) {
        max_e = std::max(max_e, std::fabs(sim.Error((i + nu) * kTy)));
        max_v = std::max(max_v, std::fabs(sim.ErrorVelocity((i + nu) * kTy)));
        max_between = std::max(max_between, std::fabs(sim.Error((i + 0.25) * kTy)));
      }
    EXPECT_LT(max_e, 1e-9);
    EXPECT_LT(max_v, 1e-8);
    EXPECT_GT(max_between, 1e-6);  // between the points the error is not zero (15 um)
  }
}

TEST(FeedforwardEstimator, TooEarlySwitchIsOneLine) {
  // t0 = 0.2 s: 6 frames cannot determine the 9 states.
  std::string msg;
  try {
    Design(EstimatorKind::kKalman, 0.0, 0.2);
  } catch (const UserError& e) {
    msg = e.what();
  }
  EXPECT_EQ(msg.find("switch_time_sec = 0.2 is too early"), 0u) << msg;
  EXPECT_THAT(msg, ::testing::Not(::testing::HasSubstr("\n")));
  std::printf("%s\n", msg.c_str());
}

}  // namespace
}  // namespace mrvs::control
