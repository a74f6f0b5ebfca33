#include "mrvs/pipeline/plant_model.h"

#include "mrvs/arm/kinematics.h"
#include "mrvs/common/error.h"
#include "mrvs/control/design.h"

namespace mrvs::pipeline {

std::unique_ptr<control::Controller> MakeVisualAxisController(const scenario::Scenario& s, int axis) {
  std::unique_ptr<control::Controller> c;
  try {
    c = control::MakeController(control::DesignController(s.plant, s.timing, s.controller));
  } catch (const UserError& e) {
    throw UserError(s.file + ": " + e.what());
  }
  const Eigen::Vector2d q0(s.arm.initial_joint_rad[0], s.arm.initial_joint_rad[1]);
  c->Reset(arm::ForwardKinematics(s.arm, q0)[axis]);
  return c;
}

}  // namespace mrvs::pipeline
