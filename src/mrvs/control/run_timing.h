#pragma once
// The counts and instants that follow from a run's periods (Fig. 2), derived in one place from the
// scenario's timing (TimingParams, the periods as given) and controller: the design's grid
// (MultirateTiming::FromParams), the controller process, the linear counterpart and the summary use them
// instead of dividing periods again.
#include <vector>

#include "mrvs/control/params.h"

namespace mrvs::control {

struct RunTiming {
  double output_period_sec = 0.0;  // Ty
  double input_period_sec = 0.0;   // Tu
  double arm_period_sec = 0.0;     // h
  double delay_sec = 0.0;          // Td
  int N = 0;                       // inputs per frame: Ty / Tu
  int M = 0;                       // rejection points per frame: N / n (the plant's order), 1 for single rate
  /// The input instants as fractions of Ty, mu_0 .. mu_N (0 and 1 included, eq (1)): timing.mu, or j / N
  /// when uniform.
  std::vector<double> mu;
  /// The rejection points as fractions of Ty, nu_1 .. nu_M (nu_M = 1, eq (2)): timing.nu, or k / M when
  /// uniform.
  std::vector<double> nu;
  int steps_per_frame = 0;          // arm steps per frame: Ty / h
  int steps_per_input = 0;          // arm steps per input slot: Tu / h
  int delay_steps = 0;              // arm steps from a frame's start until its measurement arrives: Td / h, rounded up
  int frames = 0;                   // frames of the run: duration / Ty
  int steps = 0;                    // arm steps of the run: duration / h
  int switch_frame = 0;             // the first frame at or after the feedforward switch time t0
  double switch_instant_sec = 0.0;  // switch_frame Ty

  /// One frame's counts and instants (N, M, mu, nu, the arm steps per frame and input, the delay's): from
  /// a timing whose periods are checked (each divides the next, TimingParams::IsValid), for a plant of
  /// order `plant_order`; the run's length and switch are left at 0.
  static RunTiming Frame(const TimingParams& timing, ControllerType type, int plant_order = kPlantOrder);
  /// A whole run: Frame, and the frames and arm steps of `duration_sec` (a whole number of frames) and the
  /// feedforward switch of `switch_time_sec`.
  static RunTiming Of(const TimingParams& timing, ControllerType type, double duration_sec, double switch_time_sec);

  /// The first frame whose instant i Ty is at or after `t_sec`.
  int FirstFrameAtOrAfter(double t_sec) const;
};

/// The feedforward switch (Sec. 3.2: the switch closes at the first sampling instant at or after t0), the
/// one place it is derived: RunTiming::Of and the feedforward design use these.
int SwitchFrame(double switch_time_sec, double output_period_sec);
double SwitchInstantSec(double switch_time_sec, double output_period_sec);

}  // namespace mrvs::control
