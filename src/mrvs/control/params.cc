#include "mrvs/control/params.h"

#include <cmath>

#include <fmt/core.h>

#include "mrvs/common/format.h"
#include "mrvs/common/periods.h"

namespace mrvs::control {

namespace {

std::string FormatOrders(const std::vector<int>& orders) { return FormatList({orders.begin(), orders.end()}); }

// N = Ty / Tu as a double: IsValid does not bound it, so it may lie far beyond the int range.
double InputsPerFrame(const TimingParams& t) { return std::round(t.output_period_sec / t.input_period_sec); }

// Fractions of Ty: none (uniform), or `expected` values strictly increasing inside (0, 1).
bool FractionsAreValid(const char* field, const std::vector<double>& v, double expected, ParamError* error) {
  if (v.empty()) return true;
  if (static_cast<double>(v.size()) != expected)
    return Broken(
        error, field, FormatList(v),
        fmt::format("must list {} fractions of the output period (or be empty for uniform)", FormatDouble(expected)));
  double prev = 0.0;
  for (double x : v) {
    if (!(x > prev && x < 1.0)) return Broken(error, field, FormatList(v), "must be strictly increasing inside (0, 1)");
    prev = x;
  }
  return true;
}

}  // namespace

bool PlantParams::IsValid(ParamError* error) const {
  if (!CheckPositive(error, "kp", kp) || !CheckPositive(error, "kd", kd)) return false;
  if (model != "continuous" && model != "sampled_inner_loop")
    return Broken(error, "model", model, "must be one of: continuous, sampled_inner_loop");
  return CheckPositive(error, "inner_loop_period_sec", inner_loop_period_sec);
}

bool TimingParams::IsValid(ParamError* error) const {
  if (!CheckPositive(error, "output_period_sec", output_period_sec) ||
      !CheckPositive(error, "input_period_sec", input_period_sec) ||
      !CheckPositive(error, "arm_period_sec", arm_period_sec))
    return false;
  if (input_period_sec > output_period_sec || !Divides(input_period_sec, output_period_sec))
    return Broken(error, "input_period_sec", FormatDouble(input_period_sec),
                  "must divide output_period_sec = " + FormatDouble(output_period_sec));
  if (arm_period_sec > input_period_sec || !Divides(arm_period_sec, input_period_sec))
    return Broken(error, "arm_period_sec", FormatDouble(arm_period_sec),
                  "must divide input_period_sec = " + FormatDouble(input_period_sec));
  if (!DelayIsValid("measurement_delay_sec", measurement_delay_sec, output_period_sec, error)) return false;
  const double n = InputsPerFrame(*this);
  return FractionsAreValid("mu", mu, n - 1, error) &&
         FractionsAreValid("nu", nu, std::floor(n / kPlantOrder) - 1, error);
}

bool TimingParams::IsValidFor(ControllerType type, ParamError* error) const {
  const double n = InputsPerFrame(*this);
  if (type == ControllerType::kSingleRate || std::fmod(n, kPlantOrder) == 0.0) return true;
  return Broken(
      error, "input_period_sec", FormatDouble(input_period_sec),
      fmt::format("gives N = output_period_sec / input_period_sec = {}, which must be a multiple of the plant "
                  "order n = {} (M = N / n) for a multirate controller",
                  FormatDouble(n), kPlantOrder));
}

const char* ControllerTypeName(ControllerType type) {
  switch (type) {
    case ControllerType::kSingleRate:
      return "single_rate";
    case ControllerType::kMultirate:
      return "multirate";
    case ControllerType::kMultirateFeedbackRepetitive:
      return "multirate_feedback_repetitive";
    case ControllerType::kMultirateFeedforwardRepetitive:
      return "multirate_feedforward_repetitive";
  }
  return "?";
}

bool ControllerParams::IsValid(ParamError* error) const {
  if (!HarmonicOrdersAreValid(harmonics, error)) return false;
  const bool repetitive =
      type == ControllerType::kMultirateFeedbackRepetitive || type == ControllerType::kMultirateFeedforwardRepetitive;
  if (repetitive && harmonics.empty())
    return Broken(error, "harmonics", "[]", "must list at least one order for a repetitive controller");
  if (!CheckPositive(error, "base_period_sec", base_period_sec) || !SwitchTimeIsValid(switch_time_sec, error))
    return false;
  return PolesAreValid("regulator_poles_rad_per_sec", regulator_poles_rad_per_sec, error) &&
         PolesAreValid("observer_poles_rad_per_sec", observer_poles_rad_per_sec, error) &&
         PolesAreValid("estimator_poles_rad_per_sec", estimator_poles_rad_per_sec, error);
}

bool ControllerParams::IsValidFor(const TimingParams& timing, ParamError* error) const {
  return HarmonicsBelowNyquist(harmonics, base_period_sec, timing.output_period_sec, error);
}

bool HarmonicOrdersAreValid(const std::vector<int>& harmonics, ParamError* error) {
  for (size_t i = 0; i < harmonics.size(); ++i) {
    if (harmonics[i] <= 0) return Broken(error, "harmonics", FormatOrders(harmonics), "must hold positive integers");
    for (size_t j = 0; j < i; ++j)
      if (harmonics[j] == harmonics[i])
        return Broken(error, "harmonics", FormatOrders(harmonics), "must not repeat an order");
  }
  return true;
}

bool HarmonicsBelowNyquist(const std::vector<int>& harmonics, double base_period_sec, double output_period_sec,
                           ParamError* error) {
  const double nyquist_order = base_period_sec / (2.0 * output_period_sec);  // k w_0 Ty < pi
  for (int k : harmonics)
    if (k >= nyquist_order)
      return Broken(error, "harmonics", FormatOrders(harmonics),
                    fmt::format("must lie below the Nyquist order of the output period Ty = {} s: "
                                "k < base_period_sec / (2 Ty) = {} (k = {})",
                                FormatDouble(output_period_sec), FormatDouble(nyquist_order), k));
  return true;
}

bool PolesAreValid(const char* field, const std::vector<double>& poles_rad_per_sec, ParamError* error) {
  if (poles_rad_per_sec.empty()) return Broken(error, field, "[]", "must list at least one pole");
  for (double s : poles_rad_per_sec)
    if (!(std::isfinite(s) && s < 0.0))
      return Broken(error, field, FormatList(poles_rad_per_sec),
                    "must hold negative (stable) continuous-time poles [rad/s]");
  return true;
}

bool DelayIsValid(const char* field, double delay_sec, double output_period_sec, ParamError* error) {
  return (delay_sec >= 0.0 && delay_sec <= output_period_sec) ||
         Broken(error, field, FormatDouble(delay_sec),
                fmt::format("must lie in [0, output_period_sec = {}]", FormatDouble(output_period_sec)));
}

bool SwitchTimeIsValid(double switch_time_sec, ParamError* error) {
  return CheckNonNegative(error, "switch_time_sec", switch_time_sec) &&
         (std::isfinite(switch_time_sec) ||
          Broken(error, "switch_time_sec", FormatDouble(switch_time_sec), "must be finite"));
}

}  // namespace mrvs::control
