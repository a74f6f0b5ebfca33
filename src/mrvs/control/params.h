#pragma once
// Parameters of the visual loop: the plant model (eq 26), the timing (Fig. 2) and the controller design.
// Plain structs with defaults that validate themselves (common/param_error.h); read by scenario/loader.cc.
#include <string>
#include <vector>

#include "mrvs/common/param_error.h"

namespace mrvs::control {

/// Eq (26): per workspace axis, P_c(s) = kp / (s^2 + kd s + kp) from position command to position.
struct PlantParams {
  double kp = 900.0;  // [1/s^2]
  double kd = 60.0;   // [1/s]
  /// "continuous": design on eq (26) itself. "sampled_inner_loop": design on the exact model of the
  /// arm's digital workspace loop (PD at arm_period_sec with a held torque), which eq (26) approximates.
  std::string model = "continuous";
  /// The arm period h of the sampled inner loop (the loader copies timing.arm_period_sec here).
  double inner_loop_period_sec = 0.001;

  /// kp, kd and inner_loop_period_sec positive, model one of the two.
  bool IsValid(ParamError* error) const;
};

/// The states of one workspace axis of eq (26): a multirate controller rejects the disturbance at
/// M = N / kPlantOrder points per frame.
constexpr int kPlantOrder = 2;

/// Ty unless a scenario says otherwise (the structs derived from the timing start from it too).
constexpr double kDefaultOutputPeriodSec = 0.04;

enum class ControllerType { kSingleRate, kMultirate, kMultirateFeedbackRepetitive, kMultirateFeedforwardRepetitive };

/// The periods as a scenario gives them; what follows from them (N, M, the instants, the arm steps) is
/// RunTiming's (run_timing.h).
struct TimingParams {
  double output_period_sec = kDefaultOutputPeriodSec;  // Ty: one camera frame
  double input_period_sec = 0.01;                      // Tu: the position command changes every Tu (N = Ty / Tu)
  double arm_period_sec = 0.001;                       // the arm's servo period
  double measurement_delay_sec = 0.0;  // Td: the image taken at i Ty is usable at i Ty + Td, 0 <= Td <= Ty
  /// Optional non-uniform timings of Fig. 2 as fractions of Ty: mu_1 .. mu_{N-1} (input changes) and
  /// nu_1 .. nu_{M-1} (state evaluation points); empty means uniform (mu_j = j/N, nu_k = k/M).
  std::vector<double> mu;
  std::vector<double> nu;

  /// The periods positive, Tu dividing Ty and the arm period dividing Tu, 0 <= Td <= Ty, and mu / nu empty
  /// or N - 1 / N / kPlantOrder - 1 fractions strictly increasing inside (0, 1). Safe for any values (N is
  /// not bounded here).
  bool IsValid(ParamError* error) const;
  /// The rule between a valid timing and the controller type: a multirate controller needs N to be a
  /// multiple of kPlantOrder (M = N / n rejection points).
  bool IsValidFor(ControllerType type, ParamError* error) const;
};

const char* ControllerTypeName(ControllerType type);

struct ControllerParams {
  ControllerType type = ControllerType::kMultirateFeedforwardRepetitive;
  std::vector<int> harmonics = {1, 3, 5};  // orders k of omega_0 = 2 pi / T0, eq (24)
  bool include_constant = true;            // the a_0 term of eq (24)
  double base_period_sec = 1.0;            // T0
  double switch_time_sec = 0.5;            // t0 of the feedforward switch (Sec. 3.2)
  /// Requested closed-loop poles as continuous-time values s [rad/s], placed at z = exp(s Ty).
  /// One value: every pole of that block at it; otherwise one value per pole of the block.
  std::vector<double> regulator_poles_rad_per_sec = {-20.0};
  std::vector<double> observer_poles_rad_per_sec = {-40.0};
  /// Poles of the feedforward controller's Gopinath estimator option (EstimatorKind::kGopinath, which must
  /// converge by t0); validated always, unused by the default Kalman estimator.
  std::vector<double> estimator_poles_rad_per_sec = {-80.0};

  /// Harmonic orders positive and none repeated (at least one for a repetitive type), base_period_sec
  /// positive, switch_time_sec finite and non-negative, each pole list non-empty, finite and negative.
  bool IsValid(ParamError* error) const;
  /// The rule between a valid controller and a valid timing: every harmonic below the Nyquist order of Ty.
  bool IsValidFor(const TimingParams& timing, ParamError* error) const;
};

// The rules that the structs above share with the design's own inputs (design.h: DisturbanceModel,
// DesignOptions, the switch time of DesignFeedforward), so that each is written once.
/// Harmonic orders k positive, none repeated (field "harmonics").
bool HarmonicOrdersAreValid(const std::vector<int>& harmonics, ParamError* error);
/// Every harmonic order below the Nyquist order T0 / (2 Ty) (k w_0 Ty < pi: above it the sampled
/// harmonic aliases and is not observable).
bool HarmonicsBelowNyquist(const std::vector<int>& harmonics, double base_period_sec, double output_period_sec,
                           ParamError* error);
/// A pole request [rad/s]: at least one pole, each finite and negative (stable).
bool PolesAreValid(const char* field, const std::vector<double>& poles_rad_per_sec, ParamError* error);
/// A measurement delay Td in [0, Ty].
bool DelayIsValid(const char* field, double delay_sec, double output_period_sec, ParamError* error);
/// The feedforward switch time t0 (field "switch_time_sec"): finite and non-negative.
bool SwitchTimeIsValid(double switch_time_sec, ParamError* error);

}  // namespace mrvs::control
