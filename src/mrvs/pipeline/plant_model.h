#pragma once
// The visual loop's controller for one workspace axis, designed from the scenario (plant, timing,
// controller sections; control/design.h) and offset to the camera's initial position on that axis, so
// that its outputs are absolute workspace position commands x_ref [m].
#include <memory>

#include "mrvs/control/controller.h"
#include "mrvs/scenario/scenario.h"

namespace mrvs::pipeline {

/// Axis 0: X, 1: Y. UserError "<file>: <reason>" for a design that cannot be built.
std::unique_ptr<control::Controller> MakeVisualAxisController(const scenario::Scenario& s, int axis);

}  // namespace mrvs::pipeline
