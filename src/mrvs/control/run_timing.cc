#include "mrvs/control/run_timing.h"

#include <algorithm>

#include "mrvs/common/periods.h"

namespace mrvs::control {

RunTiming RunTiming::Frame(const TimingParams& timing, ControllerType type, int plant_order) {
  RunTiming r;
  r.output_period_sec = timing.output_period_sec;
  r.input_period_sec = timing.input_period_sec;
  r.arm_period_sec = timing.arm_period_sec;
  r.delay_sec = timing.measurement_delay_sec;
  r.N = WholePeriods(timing.output_period_sec, timing.input_period_sec);
  r.M = type == ControllerType::kSingleRate ? 1 : std::max(r.N / plant_order, 1);
  r.mu = {0.0};
  for (int j = 1; j < r.N; ++j)
    r.mu.push_back(timing.mu.empty() ? static_cast<double>(j) / r.N : timing.mu[static_cast<size_t>(j - 1)]);
  r.mu.push_back(1.0);
  for (int k = 1; k <= r.M; ++k)
    r.nu.push_back(timing.nu.empty() || k == r.M ? static_cast<double>(k) / r.M
                                                 : timing.nu[static_cast<size_t>(k - 1)]);
  r.steps_per_frame = WholePeriods(timing.output_period_sec, timing.arm_period_sec);
  r.steps_per_input = WholePeriods(timing.input_period_sec, timing.arm_period_sec);
  r.delay_steps = PeriodsCovering(timing.measurement_delay_sec, timing.arm_period_sec);
  return r;
}

RunTiming RunTiming::Of(const TimingParams& timing, ControllerType type, double duration_sec, double switch_time_sec) {
  RunTiming r = Frame(timing, type);
  r.frames = WholePeriods(duration_sec, timing.output_period_sec);
  r.steps = WholePeriods(duration_sec, timing.arm_period_sec);
  r.switch_frame = SwitchFrame(switch_time_sec, timing.output_period_sec);
  r.switch_instant_sec = SwitchInstantSec(switch_time_sec, timing.output_period_sec);
  return r;
}

int RunTiming::FirstFrameAtOrAfter(double t_sec) const { return PeriodsCovering(t_sec, output_period_sec); }

int SwitchFrame(double switch_time_sec, double output_period_sec) {
  return PeriodsCovering(switch_time_sec, output_period_sec);
}

double SwitchInstantSec(double switch_time_sec, double output_period_sec) {
  return SwitchFrame(switch_time_sec, output_period_sec) * output_period_sec;
}

}  // namespace mrvs::control
