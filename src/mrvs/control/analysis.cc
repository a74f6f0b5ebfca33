#include "mrvs/control/analysis.h"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "mrvs/common/error.h"
#include "mrvs/common/periods.h"
#include "mrvs/control/linalg.h"
#include "mrvs/control/visual_axis.h"

namespace mrvs::control {

GaussLegendre GaussLegendre::Make(int n) {
  MRVS_CHECK(n >= 1, "GaussLegendre: at least one node");
  GaussLegendre g;
  g.x.resize(n);
  g.w.resize(n);
  for (int i = 0; i < n; ++i) {
    double x = std::cos(M_PI * (i + 0.75) / (n + 0.5));  // initial guess near the i-th root
    double dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = x;  // P_0, P_1
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      const double pn = n == 1 ? x : p1;
      const double pn1 = n == 1 ? 1.0 : p0;
      dp = n * (x * pn - pn1) / (x * x - 1.0);  // P_n'
      const double dx = pn / dp;
      x -= dx;
      if (std::fabs(dx) < 1e-16) break;
    }
    g.x[i] = x;
    g.w[i] = 2.0 / ((1.0 - x * x) * dp * dp);
  }
  return g;
}

// ---------------------------------------------------------------------------------------------------

AxisSimulation::AxisSimulation(const PlantParams& plant, AxisTarget target, double initial_position_m)
    : target_(std::move(target)), x0_(initial_position_m) {
  const ContinuousSystem p = AxisPlant(plant);
  A_ = p.A;
  b_ = p.b;
}

const AxisSimulation::Propagator& AxisSimulation::PropagatorFor(double tau) const {
  // Keys of 1e-12 s: two offsets closer than that give the same propagator; the state moves by less
  // than |dx/dt| * 5e-13 s between them, far below the double round-off of the positions.
  const long long key = std::llround(tau * 1e12);
  auto it = cache_.find(key);
  if (it != cache_.end()) return it->second;
  const HeldInputResponse r = ExpWithInputIntegral(A_, b_, std::max(tau, 0.0));
  Propagator prop;
  prop.Phi = r.Phi;
  prop.Gamma = r.Gamma.col(0);
  return cache_.emplace(key, prop).first->second;
}

void AxisSimulation::Run(Controller* controller, double duration_sec) {
  const double Ty = controller->output_period_sec();
  const int frames = PeriodsCovering(duration_sec, Ty);  // the frames that cover the duration
  const int N = controller->num_inputs();
  const std::vector<double>& mu = controller->mu();
  controller->Reset(x0_);
  slot_t_.clear();
  slot_x_.clear();
  slot_u_.clear();
  y_.clear();
  Eigen::Vector2d x(x0_, 0.0);
  for (int i = 0; i < frames; ++i) {
    const double t_i = i * Ty;
    const double y = target_.position(t_i) - x[0];
    y_.push_back(y);
    const bool valid = missing_frames.count(i) == 0;
    controller->Step(valid ? y : std::nan(""), valid);
    const Eigen::VectorXd& u = controller->frame_inputs();
    for (int j = 0; j < N; ++j) {
      slot_t_.push_back(t_i + mu[j] * Ty);
      slot_x_.push_back(x);
      slot_u_.push_back(u[j]);
      const Propagator& p = PropagatorFor((mu[j + 1] - mu[j]) * Ty);
      x = p.Phi * x + p.Gamma * u[j];
    }
  }
  slot_t_.push_back(frames * Ty);
  slot_x_.push_back(x);
}

int AxisSimulation::SlotOf(double t) const {
  MRVS_CHECK(!slot_u_.empty() && t >= 0.0 && t <= slot_t_.back() * (1.0 + 1e-12), "AxisSimulation: t outside the run");
  const auto it = std::upper_bound(slot_t_.begin(), slot_t_.end(), t);
  int s = static_cast<int>(it - slot_t_.begin()) - 1;
  return std::clamp(s, 0, static_cast<int>(slot_u_.size()) - 1);
}

Eigen::Vector2d AxisSimulation::PlantState(double t) const {
  const int s = SlotOf(t);
  const Propagator& p = PropagatorFor(t - slot_t_[s]);
  return p.Phi * slot_x_[s] + p.Gamma * slot_u_[s];
}

double AxisSimulation::InputAt(double t) const { return slot_u_[SlotOf(t)]; }

double AxisSimulation::Error(double t) const { return target_.position(t) - PlantState(t)[0]; }

double AxisSimulation::ErrorVelocity(double t) const { return target_.velocity(t) - PlantState(t)[1]; }

double AxisSimulation::Integral(double t0, double t1, bool error) const {
  static thread_local std::map<int, GaussLegendre> rules;
  auto it = rules.find(quadrature_points);
  if (it == rules.end()) it = rules.emplace(quadrature_points, GaussLegendre::Make(quadrature_points)).first;
  const GaussLegendre& g = it->second;
  double sum = 0.0;
  int s = SlotOf(t0);
  for (; s < static_cast<int>(slot_u_.size()) && slot_t_[s] < t1; ++s) {
    const double a = std::max(t0, slot_t_[s]), b = std::min(t1, slot_t_[s + 1]);
    if (!(b > a)) continue;
    const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
    for (size_t q = 0; q < g.x.size(); ++q) {
      const double t = mid + half * g.x[q];
      double v;
      if (error) {
        const Propagator& p = PropagatorFor(t - slot_t_[s]);
        v = target_.position(t) - (p.Phi.row(0).dot(slot_x_[s]) + p.Gamma[0] * slot_u_[s]);
      } else {
        v = target_.position(t);
      }
      sum += half * g.w[q] * v * v;
    }
  }
  return sum;
}

double AxisSimulation::SquaredErrorIntegral(double t0, double t1) const { return Integral(t0, t1, true); }

double AxisSimulation::SquaredTargetIntegral(double t0, double t1) const { return Integral(t0, t1, false); }

// ---------------------------------------------------------------------------------------------------

LiftedLoop CloseLoop(const PlantParams& plant, const MultirateTiming& timing, const LinearController& k) {
  const LiftedSystem p = Lift(AxisPlant(plant), timing);
  const int np = static_cast<int>(p.A.rows()), q = k.order();
  MRVS_CHECK(k.Cu.rows() == timing.N(), "CloseLoop: controller and timing disagree on N");
  // y = r - c x;  u = Cu xi + Du y
  LiftedLoop l;
  l.output_period_sec = timing.output_period_sec;
  l.A_cl.resize(np + q, np + q);
  l.A_cl.topLeftCorner(np, np) = p.A - p.B * k.Du * p.C;
  l.A_cl.topRightCorner(np, q) = p.B * k.Cu;
  l.A_cl.bottomLeftCorner(q, np) = -k.Bk * p.C;
  l.A_cl.bottomRightCorner(q, q) = k.Ak;
  l.B_cl.resize(np + q);
  l.B_cl.head(np) = p.B * k.Du;
  l.B_cl.tail(q) = k.Bk;
  l.C_e = Eigen::RowVectorXd::Zero(np + q);
  l.C_e.head(np) = -p.C;
  l.C_t = Eigen::RowVectorXd::Zero(np + q);
  l.C_t.head(np) = p.C;
  return l;
}

LiftedLoop CloseLoop(const PlantParams& plant, const ControllerDesign& design) {
  const ObserverFeedbackDesign& d = design.feedforward ? design.feedforward->c2 : *design.feedback;
  return CloseLoop(plant, d.timing, d.controller);
}

FrequencyPoint EvaluateLoop(const LiftedLoop& loop, double freq_hz) {
  using Complex = std::complex<double>;
  const Complex z = std::exp(Complex(0.0, 2.0 * M_PI * freq_hz * loop.output_period_sec));
  Eigen::MatrixXcd M = -loop.A_cl.cast<Complex>();
  M.diagonal().array() += z;
  const Eigen::VectorXcd x = M.partialPivLu().solve(loop.B_cl.cast<Complex>());
  FrequencyPoint fp;
  fp.freq_hz = freq_hz;
  fp.S = 1.0 + (loop.C_e.cast<Complex>() * x)(0);
  fp.T = (loop.C_t.cast<Complex>() * x)(0);
  return fp;
}

double ErrorRatio(const PlantParams& plant, Controller* controller, double w, double settle_time_sec,
                  double window_sec) {
  AxisTarget target{[w](double t) { return std::sin(w * t); }, [w](double t) { return w * std::cos(w * t); }};
  AxisSimulation sim(plant, target, 0.0);
  sim.Run(controller, settle_time_sec + window_sec);
  const double t1 = settle_time_sec + window_sec;
  return std::sqrt(sim.SquaredErrorIntegral(settle_time_sec, t1) / sim.SquaredTargetIntegral(settle_time_sec, t1));
}

}  // namespace mrvs::control
