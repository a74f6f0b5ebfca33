#pragma once
// The exact linear counterpart of a pipeline run of the same scenario. Per workspace axis, the plant (26)
// starts at rest at the camera's initial position (forward kinematics of arm.initial_joint_rad), the
// target's true motion p_WO(t) is the disturbance, the scenario's controller gets y[i] = e(i Ty) (no
// images; frames listed in faults are missing, as in the pipeline), and the plant is solved exactly between
// input changes. mrvs_analyze simulate runs it alone; mrvs_run runs it after a run, in the launcher's process,
// with the run's design.
#include <string>

#include "mrvs/control/design.h"
#include "mrvs/io/json.h"
#include "mrvs/scenario/scenario.h"

namespace mrvs::pipeline {

/// Simulates the counterpart and writes DIR/errors.csv (t_sec, p_WO_x, p_WO_y, p_WC_x, p_WC_y, e_x, e_y at
/// the arm period, e = p_WO - p_WC). Returns its summary: the steady-state RMS error over the last base
/// period, exact and from the samples, the error at the design's rejection points and the transient
/// figures. RunError if DIR/errors.csv cannot be written.
io::Json SimulateLinearCounterpart(const scenario::Scenario& s, const control::ControllerDesign& design,
                                   const std::string& dir);

}  // namespace mrvs::pipeline
