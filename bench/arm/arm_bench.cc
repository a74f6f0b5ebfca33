// One 1 ms arm step: DOB update, workspace PD, exact linearisation, torque, one RK4 period of the
// nonlinear dynamics, outputs. The command moves on a small circle so the arm really works.
#include <benchmark/benchmark.h>

#include <cmath>

#include "mrvs/arm/kinematics.h"
#include "mrvs/arm/simulator.h"

namespace {

void RunSteps(benchmark::State& state, const mrvs::arm::ArmParams& p) {
  mrvs::arm::ArmSimulator sim(p, 1e-3);
  const Eigen::Vector2d x0 = sim.state().p_WC_m;
  constexpr int kPeriod = 1000;  // a 1 Hz circle of 5 cm radius
  Eigen::Vector2d cmd[kPeriod];
  for (int k = 0; k < kPeriod; ++k)
    cmd[k] = x0 + 0.05 * Eigen::Vector2d(std::cos(2 * M_PI * k / kPeriod) - 1.0, std::sin(2 * M_PI * k / kPeriod));
  int k = 0;
  for (auto _ : state) {
    sim.Step(cmd[k]);
    benchmark::DoNotOptimize(sim.state().p_WC_m);
    if (++k == kPeriod) k = 0;
  }
  state.counters["saturated_steps"] = static_cast<double>(sim.saturated_steps());
}

void BM_ArmStep(benchmark::State& state) { RunSteps(state, mrvs::arm::ArmParams{}); }
BENCHMARK(BM_ArmStep);

void BM_ArmStepPayloadAndFriction(benchmark::State& state) {
  mrvs::arm::ArmParams p;
  p.payload_kg = 0.25;
  p.viscous_friction_nms = {0.5, 0.2};
  p.nominal_inertia_scale = 0.8;
  RunSteps(state, p);
}
BENCHMARK(BM_ArmStepPayloadAndFriction);

void BM_ForwardKinematicsAndJacobian(benchmark::State& state) {
  const mrvs::arm::ArmParams p;
  Eigen::Vector2d q(0.3, 1.6);
  for (auto _ : state) {
    benchmark::DoNotOptimize(mrvs::arm::ForwardKinematics(p, q));
    benchmark::DoNotOptimize(mrvs::arm::Jacobian(p, q));
    q(0) += 1e-6;
  }
}
BENCHMARK(BM_ForwardKinematicsAndJacobian);

}  // namespace
