#include "mrvs/control/params.h"

#include "mrvs/common/periods.h"

namespace mrvs::control {

int TimingParams::N() const { return WholePeriods(output_period_sec, input_period_sec); }

int TimingParams::M(ControllerType type) const { return type == ControllerType::kSingleRate ? 1 : N() / kPlantOrder; }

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
