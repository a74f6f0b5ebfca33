// The perfect-rejection design (eqs (15)-(23)), the single-rate regulator equations, the feedforward
// design of Sec. 3.2, each checked against the equation it must satisfy, and the exact text of the
// errors for designs that cannot be built.
#include "mrvs/control/design.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <complex>
#include <filesystem>

#include <unsupported/Eigen/MatrixFunctions>

#include "mrvs/common/error.h"
#include "mrvs/control/analysis.h"
#include "mrvs/control/linalg.h"
#include "mrvs/control/visual_axis.h"
#include "mrvs/scenario/loader.h"

namespace mrvs::control {
namespace {

DisturbanceModel Harmonics(std::vector<int> k, bool constant = true) {
  DisturbanceModel d;
  d.constant = constant;
  d.harmonics = std::move(k);
  return d;
}

DesignOptions DistinctPoles() {
  DesignOptions o;
  o.regulator_poles_rad_per_sec = {-20.0, -26.0};
  o.observer_poles_rad_per_sec = {-40.0, -47.0, -55.0, -63.0};
  return o;
}

const ContinuousSystem kPlant = AxisErrorSystem(PlantParams{});
const MultirateTiming kTiming = MultirateTiming::Uniform(0.04, 4, 2);

std::vector<double> SortedReal(const Eigen::MatrixXd& A) {
  std::vector<double> v;
  for (auto z : SortedEigenvalues(A)) {
    EXPECT_LT(std::fabs(z.imag()), 1e-6) << "eigenvalue " << z.real() << " + " << z.imag() << "j";
    v.push_back(z.real());
  }
  return v;
}

std::vector<double> ExpSorted(const std::vector<double>& s, double Ty) {
  std::vector<double> z;
  for (double v : s) z.push_back(std::exp(v * Ty));
  std::sort(z.begin(), z.end());
  return z;
}

TEST(Design, FdZeroesTheDisturbanceAtEveryIntersamplePoint) {
  const ObserverFeedbackDesign d = DesignMultirate(kPlant, Harmonics({1, 3, 5}), kTiming, DesignOptions{});
  ASSERT_EQ(d.F_d.rows(), 4);
  ASSERT_EQ(d.F_d.cols(), 7);
  for (int k = 0; k < kTiming.M(); ++k) {
    // Eq (19): A~_pdk + B~_pk F_d = 0. Round-off of a 4x4 solve on entries of order 1.
    const Eigen::MatrixXd Apd = d.lifted.A_tilde[k].block(0, 2, 2, 7);
    const Eigen::MatrixXd Bp = d.lifted.B_tilde[k].topRows(2);
    EXPECT_LT((Apd + Bp * d.F_d).norm(), 1e-12 * (1 + Apd.norm())) << "k = " << k + 1;
  }
}

TEST(Design, RegulatorFollowsTheSampledContinuousDesign) {
  DesignOptions o = DistinctPoles();
  o.observer_poles_rad_per_sec = {-40.0, -47.0};  // plant and constant: a 2-state reduced observer
  const ObserverFeedbackDesign d = DesignMultirate(kPlant, Harmonics({}), kTiming, o);
  const Eigen::MatrixXd Acl = d.lifted.A.topLeftCorner(2, 2) + d.lifted.B.topRows(2) * d.F_p;
  // Distinct real poles: eigenvalues are well conditioned, 1e-10 covers the 2x2 eigen solver.
  const std::vector<double> got = SortedReal(Acl), want = ExpSorted({-20.0, -26.0}, 0.04);
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-10);
  // Phi = e^{(A - b K_c) Ty} for the continuous state feedback with the same poles, K_c = [k1, k2] by
  // hand: A - b K_c = [[0, 1], [-kp (1 - k1), -(kd - kp k2)]] (b = [0; -kp]) has the characteristic
  // polynomial s^2 + (kd - kp k2) s + kp (1 - k1) = (s - s1)(s - s2).
  const double kp = 900.0, kd = 60.0, s1 = -20.0, s2 = -26.0;
  const double k2 = (kd + (s1 + s2)) / kp, k1 = 1.0 - s1 * s2 / kp;
  Eigen::Matrix2d Ac;
  Ac << 0.0, 1.0, -kp + kp * k1, -kd + kp * k2;
  const Eigen::Matrix2d Phi = (Ac * 0.04).exp();
  EXPECT_LT((Acl - Phi).norm(), 1e-12);
  // Least-norm: F_p lies in the row space of B_p (F_p = B_p^T X).
  const Eigen::MatrixXd Bp = d.lifted.B.topRows(2);
  const Eigen::MatrixXd X = (Bp * Bp.transpose()).ldlt().solve(Bp * d.F_p);
  EXPECT_LT((Bp.transpose() * X - d.F_p).norm(), 1e-12 * d.F_p.norm());
}

TEST(Design, RepeatedPolesArePlacedAsAPolynomial) {
  // One value puts every pole there. A repeated eigenvalue is ill conditioned (it splits by ~eps^(1/m)),
  // so the check is the characteristic polynomial itself: Cayley-Hamilton, (A^ - z I)^m = 0.
  const ObserverFeedbackDesign d = DesignMultirate(kPlant, Harmonics({1, 3, 5}), kTiming, DesignOptions{});
  const double z = std::exp(-40.0 * 0.04);
  const int m = d.observer.order();
  ASSERT_EQ(m, 8);
  const Eigen::MatrixXd P = PolynomialOfMatrix(PolynomialFromRoots(std::vector<double>(m, z)), d.observer.A_hat);
  // Relative to ||A^||^m, the scale of the terms that cancel; 1e-9 leaves room for the gain's error.
  EXPECT_LT(P.norm(), 1e-9 * std::pow(d.observer.A_hat.norm(), m));
}

TEST(Design, GopinathObserverEquations) {
  const ObserverFeedbackDesign d = DesignMultirate(kPlant, Harmonics({2}), kTiming, DistinctPoles());
  const GopinathObserver& o = d.observer;
  const std::vector<double> got = SortedReal(o.A_hat), want = ExpSorted({-40.0, -47.0, -55.0, -63.0}, 0.04);
  // Four distinct poles of a reduced pair with moderate conditioning: 1e-8.
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-8);
  // With the true v = W x - L y, (15) and (16) hold exactly for any state and input.
  Eigen::VectorXd x(5), u(4);
  x << 0.02, -0.3, 0.4, 0.1, -2.0;
  u << 0.3, -0.1, 0.25, 0.6;
  const double y = d.lifted.C.dot(x);
  const Eigen::VectorXd v = o.W * x - o.L * y;
  EXPECT_LT((o.C_hat * v + o.d_hat * y - x).norm(), 1e-14);  // (16)
  const Eigen::VectorXd x1 = d.lifted.A * x + d.lifted.B * u;
  const double y1 = d.lifted.C.dot(x1);
  EXPECT_LT((o.A_hat * v + o.b_hat * y + o.J_hat * u - (o.W * x1 - o.L * y1)).norm(), 1e-13);  // (15)
  EXPECT_EQ(o.StateFor(x, y), v);
}

TEST(Design, ControllerIsEq23WithoutDelay) {
  const ObserverFeedbackDesign d = DesignMultirate(kPlant, Harmonics({1, 3, 5}), kTiming, DesignOptions{});
  const GopinathObserver& o = d.observer;
  const LinearController& k = d.controller;
  EXPECT_LT((k.Ak - (o.A_hat + o.J_hat * d.F * o.C_hat)).norm(), 1e-13);
  EXPECT_LT((k.Bk - (o.b_hat + o.J_hat * d.F * o.d_hat)).norm(), 1e-13);
  EXPECT_LT((k.Cu - d.F * o.C_hat).norm(), 1e-13);
  EXPECT_LT((k.Du - d.F * o.d_hat).norm(), 1e-13);
  EXPECT_EQ(k.Co, k.Cu);
  for (bool pre : d.pre_slot) EXPECT_FALSE(pre);
}

TEST(Design, ClosedLoopPolesAreRegulatorAndObserverPoles) {
  // Separation: the loop of the real plant and the controller has exactly the regulator and observer
  // poles (the disturbance modes are exogenous). With delay, the pre-slot states add poles at 0.
  DesignOptions o = DistinctPoles();
  for (double delay : {0.0, 0.015}) {
    o.delay_sec = delay;
    const ObserverFeedbackDesign d = DesignMultirate(kPlant, Harmonics({2}), kTiming, o);
    const LiftedLoop loop = CloseLoop(PlantParams{}, d.timing, d.controller);
    std::vector<double> want = ExpSorted({-20.0, -26.0, -40.0, -47.0, -55.0, -63.0}, 0.04);
    const int pre = static_cast<int>(std::count(d.pre_slot.begin(), d.pre_slot.end(), true));
    EXPECT_EQ(pre, delay > 0 ? 2 : 0);  // Td = 15 ms: slots starting at 0 and 10 ms
    for (int i = 0; i < pre; ++i) want.insert(want.begin(), 0.0);
    const std::vector<double> got = SortedReal(loop.A_cl);
    ASSERT_EQ(got.size(), want.size());
    // The zero poles of the pre-slot delay states form a Jordan-free block; 1e-7 covers the 9x9 solver.
    for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-7) << "delay " << delay;
  }
}

TEST(Design, SingleRateSolvesTheOutputRegulationEquations) {
  const ObserverFeedbackDesign d = DesignSingleRate(kPlant, Harmonics({1, 3, 5}), 0.04, DesignOptions{});
  ASSERT_EQ(d.N(), 1);
  const Eigen::MatrixXd Ap = d.lifted.A.topLeftCorner(2, 2), Apd = d.lifted.A.topRightCorner(2, 7),
                        Ad = d.lifted.A.bottomRightCorner(7, 7);
  const Eigen::VectorXd bp = d.lifted.B.topRows(2).col(0);
  // Pi A_d = A_p Pi + A_pd + b_p Gamma and c_p Pi = 0: round-off of a 21-unknown solve.
  EXPECT_LT((d.Pi * Ad - Ap * d.Pi - Apd - bp * d.Gamma).norm(), 1e-11 * (1 + Apd.norm()));
  EXPECT_LT((kPlant.c * d.Pi).norm(), 1e-12);
  EXPECT_LT((d.F_d - (d.Gamma - d.F_p * d.Pi)).norm(), 1e-14);
  // Distinct regulator poles land exactly (single input, discrete Ackermann).
  DesignOptions o = DistinctPoles();
  o.observer_poles_rad_per_sec = {-40.0};
  const ObserverFeedbackDesign e = DesignSingleRate(kPlant, Harmonics({3}), 0.04, o);
  const std::vector<double> got = SortedReal(e.lifted.A.topLeftCorner(2, 2) + e.lifted.B.topRows(2) * e.F_p);
  const std::vector<double> want = ExpSorted({-20.0, -26.0}, 0.04);
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-10);
}

TEST(Design, FeedforwardPieces) {
  DesignOptions o;
  // The Gopinath estimator option (the default Kalman estimator: estimator_test.cc).
  const FeedforwardDesign f =
      DesignFeedforward(kPlant, Harmonics({1, 3, 5}), kTiming, o, {-80.0}, 0.5, EstimatorKind::kGopinath);
  EXPECT_EQ(f.estimator_kind, EstimatorKind::kGopinath);
  EXPECT_EQ(DesignFeedforward(kPlant, Harmonics({1, 3, 5}), kTiming, o, {-80.0}, 0.5).estimator_kind,
            EstimatorKind::kKalman);
  EXPECT_EQ(f.c2.nd(), 1);  // C2: the constant only
  EXPECT_EQ(f.harmonic_offset, 3);
  EXPECT_EQ(f.switch_frame, 13);  // first i with i Ty >= 0.5 s
  // Eq (22) is linear in the columns of A~_pd: the constant column of the full F_d is C2's F_d.
  EXPECT_LT((f.F_d_full.col(0) - f.c2.F_d.col(0)).norm(), 1e-12);
  // A_dd of (25) is e^{A_cd Ty} of the harmonic block.
  DisturbanceModel h = Harmonics({1, 3, 5}, false);
  const Eigen::MatrixXd Add = (h.A() * 0.04).exp();
  // Two matrix exponentials (9x9 and 6x6, scaling and squaring): round-off, relative.
  EXPECT_LT((f.A_dd - Add).norm(), 1e-13 * Add.norm());
  EXPECT_LT(f.estimator_residual, FeedforwardDesign::kMaxEstimatorResidual);
  // ||A^_e^13|| computed here by repeated multiplication.
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(8, 8);
  for (int i = 0; i < 13; ++i) P *= f.estimator.A_hat;
  EXPECT_NEAR(f.estimator_residual, SpectralNorm(P), 1e-12);
  // The noise gain by running the estimator (15)-(16) on unit impulses y[i] = [i == m] (u does not enter
  // the estimation error) and summing the squared latched feedforward F_dh x^_dh[13].
  const GopinathObserver& e = f.estimator;
  double sum2 = 0.0;
  for (int m = 0; m <= 13; ++m) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(e.order());
    for (int i = 0; i < 13; ++i) v = e.A_hat * v + e.b_hat * (i == m ? 1.0 : 0.0);
    const Eigen::VectorXd x = e.Estimate(v, m == 13 ? 1.0 : 0.0);
    sum2 += (f.F_dh * x.segment(3, 6)).squaredNorm();
  }
  EXPECT_NEAR(f.estimator_noise_gain / std::sqrt(sum2), 1.0, 1e-12);
  EXPECT_GT(f.estimator_noise_gain, 100.0);  // fast poles: ~985 per unit noise
}

std::string DesignError(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

TEST(Design, BadDesignsAreOneClearLine) {
  MultirateTiming three = MultirateTiming::Uniform(0.04, 4, 3);
  EXPECT_EQ(DesignError([&] { DesignMultirate(kPlant, Harmonics({1}), three, DesignOptions{}); }),
            "multirate perfect rejection needs M = N / n: with N = 4 inputs per frame and plant order n = 2, "
            "M = 3 state evaluation points make B~_p of eq (22) 6 x 4, not square");
  DesignOptions unstable;
  unstable.regulator_poles_rad_per_sec = {-20.0, 5.0};
  EXPECT_EQ(DesignError([&] { DesignMultirate(kPlant, Harmonics({1}), kTiming, unstable); }),
            "regulator_poles_rad_per_sec = [-20, 5] must hold negative (stable) continuous-time poles [rad/s]");
  DesignOptions count;
  count.observer_poles_rad_per_sec = {-40.0, -50.0, -60.0};
  EXPECT_EQ(DesignError([&] { DesignMultirate(kPlant, Harmonics({1}), kTiming, count); }),
            "observer_poles_rad_per_sec = [-40, -50, -60] lists 3 poles, but the reduced-order observer has 4 (or "
            "give one value for all)");
  EXPECT_EQ(DesignError([&] { DesignMultirate(kPlant, Harmonics({13}), kTiming, DesignOptions{}); }),
            "harmonics = [13] must lie below the Nyquist order of the output period Ty = 0.04 s: k < base_period_sec "
            "/ (2 Ty) = 12.5 (k = 13)");
  EXPECT_EQ(DesignError([&] {
              DesignFeedforward(kPlant, Harmonics({1, 3, 5}), kTiming, DesignOptions{}, {-30.0}, 0.5,
                                EstimatorKind::kGopinath);
            }),
            "estimator_poles_rad_per_sec = [-30] leave the disturbance estimator unconverged at the switch (t0 = 0.5 "
            "s, frame 13): ||A^^k|| = 3.32 > 0.001 after k = 13 updates; use faster poles or a later "
            "switch_time_sec");
  // The Kalman estimator has no poles to converge; it needs the full state observable before t0.
  EXPECT_EQ(DesignError([&] {
              DesignFeedforward(kPlant, Harmonics({1, 3, 5}), kTiming, DesignOptions{}, {-30.0}, 0.5);
            }),
            "");
  EXPECT_EQ(DesignError([&] {
              DesignFeedforward(kPlant, Harmonics({1, 3, 5}), kTiming, DesignOptions{}, {-80.0}, 0.2);
            }),
            "switch_time_sec = 0.2 is too early: the disturbance estimate latched at frame 5 is not "
            "converged, the 9 states of the full model are not observable from the 6 frames before it (prior error "
            "left 1 > 0.001); use a later switch time");
  DesignOptions late;
  late.delay_sec = 0.05;
  EXPECT_EQ(DesignError([&] { DesignMultirate(kPlant, Harmonics({1}), kTiming, late); }),
            "delay_sec = 0.05 must lie in [0, output_period_sec = 0.04]");
  EXPECT_EQ(DesignError([&] {
              DesignFeedforward(kPlant, Harmonics({1, 3, 5}), kTiming, DesignOptions{}, {-80.0}, -1.0);
            }),
            "switch_time_sec = -1 must be non-negative");
  EXPECT_EQ(DesignError([&] { DesignFeedforward(kPlant, Harmonics({}), kTiming, DesignOptions{}, {-80.0}, 0.5); }),
            "harmonics = [] must list at least one order for a repetitive controller");
  EXPECT_EQ(DesignError([&] {
              DesignMultirate(kPlant, Harmonics({3, 3}), kTiming, DesignOptions{});
            }),
            "harmonics = [3, 3] must not repeat an order");
  PlantParams other;
  other.model = "pid";
  EXPECT_EQ(DesignError([&] { AxisErrorSystem(other); }), "model = pid must be one of: continuous, sampled_inner_loop");
}

// Parameters given to the library directly are refused with their struct's first broken rule, as
// IsValid words it (params_test.cc tests each rule).
TEST(Design, InvalidParametersAreRefusedWithTheFieldsRule) {
  const auto error = [](const PlantParams& p, const TimingParams& t, const ControllerParams& c) {
    return DesignError([&] { DesignController(p, t, c); });
  };
  EXPECT_EQ(error(PlantParams{}, TimingParams{}, ControllerParams{}), "");
  PlantParams p;
  p.kd = 0.0;
  EXPECT_EQ(error(p, TimingParams{}, ControllerParams{}), "kd = 0 must be positive");
  TimingParams t;
  t.measurement_delay_sec = 0.05;
  EXPECT_EQ(error(PlantParams{}, t, ControllerParams{}),
            "measurement_delay_sec = 0.05 must lie in [0, output_period_sec = 0.04]");
  TimingParams odd;
  odd.output_period_sec = 0.03;  // N = 3
  EXPECT_EQ(error(PlantParams{}, odd, ControllerParams{}),
            "input_period_sec = 0.01 gives N = output_period_sec / input_period_sec = 3, which must be a multiple of "
            "the plant order n = 2 (M = N / n) for a multirate controller");
  ControllerParams c;
  c.switch_time_sec = -1.0;
  EXPECT_EQ(error(PlantParams{}, TimingParams{}, c), "switch_time_sec = -1 must be non-negative");
  ControllerParams feedback;
  feedback.type = ControllerType::kMultirateFeedbackRepetitive;
  feedback.harmonics.clear();
  EXPECT_EQ(error(PlantParams{}, TimingParams{}, feedback),
            "harmonics = [] must list at least one order for a repetitive controller");
  ControllerParams high;
  high.harmonics = {1, 13};
  EXPECT_EQ(error(PlantParams{}, TimingParams{}, high),
            "harmonics = [1, 13] must lie below the Nyquist order of the output period Ty = 0.04 s: k < "
            "base_period_sec / (2 Ty) = 12.5 (k = 13)");
}

// plant.model = sampled_inner_loop: the continuous equivalent's zero-order-hold discretisation at the arm
// period h must be exactly the sampled PD loop of docs/ARM.md (A_d = Phi - Gamma [kp kd], b_d = Gamma kp).
TEST(Design, SampledInnerLoopEquivalentDiscretisesToTheArmLoop) {
  PlantParams p;
  p.model = "sampled_inner_loop";
  p.inner_loop_period_sec = 0.001;
  const ContinuousSystem c = AxisPlant(p);
  const double h = 0.001, kp = p.kp, kd = p.kd;
  Eigen::Matrix2d Ad;
  Ad << 1 - kp * h * h / 2, h - kd * h * h / 2, -kp * h, 1 - kd * h;
  const Eigen::Vector2d bd(kp * h * h / 2, kp * h);
  const HeldInputResponse r = ExpWithInputIntegral(c.A, c.b, h);
  // Round-off of the matrix logarithm and exponential of a 2 x 2 matrix with entries ~1e3: ~1e-12.
  EXPECT_LT((r.Phi - Ad).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((r.Gamma.col(0) - bd).cwiseAbs().maxCoeff(), 1e-12);
  // It differs measurably from eq (26) (the digital loop lags the continuous PD).
  PlantParams cont;
  const HeldInputResponse r26 = ExpWithInputIntegral(AxisPlant(cont).A, AxisPlant(cont).b, h);
  EXPECT_GT((r26.Phi - Ad).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(Design, EveryScenarioFileDesigns) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator("config")) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const scenario::Scenario s = scenario::LoadScenario(e.path().string());
    const ControllerDesign d = DesignController(s.plant, s.timing, s.controller);
    EXPECT_EQ(d.type, s.controller.type);
    ++n;
  }
  EXPECT_GE(n, 4);
}

}  // namespace
}  // namespace mrvs::control
