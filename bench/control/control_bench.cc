// Speed of the control library on the default design (paper scenario: Ty = 40 ms, N = 4, harmonics
// 1, 3, 5 and the constant):
//  - Step: one controller step (one per 40 ms frame in a run);
//  - Design: designing the scenario's controller from its parameters;
//  - Fig8Response: the three designs of Fig. 8 and their S, T at 403 frequencies;
//  - Fig10Sweep: E_R(k) for k = 1..12, a multirate and a single-rate controller each, designed and
//    simulated exactly from rest to t_s + k T0.
#include <benchmark/benchmark.h>

#include <cmath>

#include "mrvs/control/analysis.h"
#include "mrvs/control/controller.h"

namespace mrvs::control {
namespace {

ControllerParams Params(ControllerType type) {
  ControllerParams c;
  c.type = type;
  return c;
}

void BM_Step(benchmark::State& state, ControllerType type, double delay_sec) {
  TimingParams t;
  t.measurement_delay_sec = delay_sec;
  const ControllerParams c = Params(type);
  auto ctrl = MakeController(DesignController(PlantParams{}, t, c));
  ctrl->Reset(0.3);
  // Measurements of a realistic size; the index wraps so the loop never leaves the cache.
  double y[64];
  for (int i = 0; i < 64; ++i) y[i] = 1e-3 * std::sin(0.37 * i);
  int i = 0;
  for (auto _ : state) {
    const Eigen::VectorXd& u = ctrl->Step(y[i++ & 63]);
    benchmark::DoNotOptimize(u.data());
  }
}
BENCHMARK_CAPTURE(BM_Step, single_rate, ControllerType::kSingleRate, 0.0);
BENCHMARK_CAPTURE(BM_Step, multirate, ControllerType::kMultirate, 0.0);
BENCHMARK_CAPTURE(BM_Step, multirate_feedback_repetitive, ControllerType::kMultirateFeedbackRepetitive, 0.0);
BENCHMARK_CAPTURE(BM_Step, multirate_feedback_repetitive_delay_15ms, ControllerType::kMultirateFeedbackRepetitive,
                  0.015);
// Before the switch the feedforward controller also runs its estimator; the benchmark's many steps put
// it after the switch (C2 plus the open-loop propagation, eq (25)) almost always.
BENCHMARK_CAPTURE(BM_Step, multirate_feedforward_repetitive, ControllerType::kMultirateFeedforwardRepetitive, 0.0);

void BM_StepFeedforwardBeforeSwitch(benchmark::State& state) {
  ControllerParams c = Params(ControllerType::kMultirateFeedforwardRepetitive);
  c.switch_time_sec = 1e6;  // the estimator runs on every step
  auto ctrl = MakeController(DesignController(PlantParams{}, TimingParams{}, c));
  ctrl->Reset(0.3);
  int i = 0;
  for (auto _ : state) {
    const Eigen::VectorXd& u = ctrl->Step(1e-3 * ((i++ & 7) - 3.5));
    benchmark::DoNotOptimize(u.data());
  }
}
BENCHMARK(BM_StepFeedforwardBeforeSwitch);

void BM_Design(benchmark::State& state) {
  for (auto _ : state) {
    ControllerDesign d =
        DesignController(PlantParams{}, TimingParams{}, Params(ControllerType::kMultirateFeedforwardRepetitive));
    benchmark::DoNotOptimize(d.feedforward->F_dh.data());
  }
}
BENCHMARK(BM_Design)->Unit(benchmark::kMicrosecond);

void BM_Fig8Response(benchmark::State& state) {
  const PlantParams plant;
  const TimingParams timing;
  for (auto _ : state) {
    double sum = 0.0;
    for (ControllerType type : {ControllerType::kMultirateFeedbackRepetitive,
                                ControllerType::kMultirateFeedforwardRepetitive, ControllerType::kSingleRate}) {
      const LiftedLoop loop = CloseLoop(plant, DesignController(plant, timing, Params(type)));
      for (int i = 0; i < 403; ++i) {
        const FrequencyPoint p = EvaluateLoop(loop, 0.05 * std::pow(250.0, i / 402.0));
        sum += std::abs(p.S) + std::abs(p.T);
      }
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_Fig8Response)->Unit(benchmark::kMillisecond);

void BM_Fig10Sweep(benchmark::State& state) {
  const PlantParams plant;
  const TimingParams timing;
  for (auto _ : state) {
    double sum = 0.0;
    for (int k = 1; k <= 12; ++k) {
      for (ControllerType type : {ControllerType::kMultirateFeedbackRepetitive, ControllerType::kSingleRate}) {
        ControllerParams c = Params(type);
        c.harmonics = {k};
        auto ctrl = MakeController(DesignController(plant, timing, c));
        sum += ErrorRatio(plant, ctrl.get(), k * 2.0 * M_PI, 2.0, k * 1.0);
      }
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_Fig10Sweep)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mrvs::control
