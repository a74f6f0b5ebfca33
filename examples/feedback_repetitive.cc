// A camera measures every Ty = 40 ms, the plant takes a new position command every Tu = 10 ms. A target
// moving as sin(w0 t) + 0.3 sin(3 w0 t) (T0 = 1 s) is rejected perfectly at M = 2 points per frame by the
// multirate feedback repetitive controller, at the frame instants only by the single-rate one.
#include <cmath>
#include <cstdio>

#include "mrvs/control/analysis.h"
#include "mrvs/control/controller.h"
#include "mrvs/control/design.h"

int main() {
  mrvs::control::PlantParams plant;    // eq. (26): kp = 900 1/s^2, kd = 60 1/s
  mrvs::control::TimingParams timing;  // Ty = 40 ms, Tu = 10 ms: N = 4
  const double w0 = 2 * M_PI;          // T0 = 1 s
  mrvs::control::AxisTarget target{[=](double t) { return std::sin(w0 * t) + 0.3 * std::sin(3 * w0 * t); },
                                   [=](double t) { return w0 * std::cos(w0 * t) + 0.9 * w0 * std::cos(3 * w0 * t); }};
  for (auto type :
       {mrvs::control::ControllerType::kMultirateFeedbackRepetitive, mrvs::control::ControllerType::kSingleRate}) {
    mrvs::control::ControllerParams params;
    params.type = type;
    params.harmonics = {1, 3};  // the internal model: w0 and 3 w0 (and the constant)
    auto controller = mrvs::control::MakeController(mrvs::control::DesignController(plant, timing, params));
    mrvs::control::AxisSimulation sim(plant, target, 0.0);
    sim.Run(controller.get(), 10.0);
    // The last base period: RMS of the continuous error, and the error at the frame instants.
    const double rms = std::sqrt(sim.SquaredErrorIntegral(9.0, 10.0) / 1.0);
    double at_frames = 0.0;
    for (int i = 225; i < 250; ++i)
      at_frames = std::fmax(at_frames, std::fabs(sim.Error(i * timing.output_period_sec)));
    std::printf("%s: steady-state RMS error %.3e, max at the frame instants %.3e\n",
                mrvs::control::ControllerTypeName(type), rms, at_frames);
  }
  return 0;
}
