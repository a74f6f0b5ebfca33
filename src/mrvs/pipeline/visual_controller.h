#pragma once
// The visual loop's controller for one workspace axis, designed from the scenario (plant, timing,
// controller sections; control/design.h) and offset to the camera's initial position on that axis, so
// that its outputs are absolute workspace position commands x_ref [m].
#include <memory>

#include "mrvs/control/controller.h"
#include "mrvs/control/design.h"
#include "mrvs/scenario/scenario.h"

namespace mrvs::pipeline {

/// The visual controller's design for the scenario, made once per process and passed along (its axes,
/// the linear counterpart, the summary). UserError "<file>: <reason>" for a design that cannot be built.
control::ControllerDesign DesignVisualController(const scenario::Scenario& s);

/// The controller of axis 0 (X) or 1 (Y), from the design, offset to the camera's initial position.
std::unique_ptr<control::Controller> MakeVisualAxisController(const scenario::Scenario& s,
                                                              const control::ControllerDesign& design, int axis);

}  // namespace mrvs::pipeline
