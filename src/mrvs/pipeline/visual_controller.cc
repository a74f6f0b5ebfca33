#include "mrvs/pipeline/visual_controller.h"

#include "mrvs/arm/kinematics.h"
#include "mrvs/common/error.h"
#include "mrvs/control/design.h"

namespace mrvs::pipeline {

control::ControllerDesign DesignVisualController(const scenario::Scenario& s) {
  try {
    return control::DesignController(s.plant, s.timing, s.controller);
  } catch (const UserError& e) {
    throw UserError(s.file + ": " + e.what());
  }
}

std::unique_ptr<control::Controller> MakeVisualAxisController(const scenario::Scenario& s,
                                                              const control::ControllerDesign& design, int axis) {
  std::unique_ptr<control::Controller> c = control::MakeController(design);
  const Eigen::Vector2d q0(s.arm.initial_joint_rad[0], s.arm.initial_joint_rad[1]);
  c->Reset(arm::ForwardKinematics(s.arm, q0)[axis]);
  return c;
}

}  // namespace mrvs::pipeline
