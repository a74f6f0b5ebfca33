#include "mrvs/control/params.h"

#include <cmath>

namespace mrvs::control {

int TimingParams::N() const { return static_cast<int>(std::lround(output_period_sec / input_period_sec)); }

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

}  // namespace mrvs::control
