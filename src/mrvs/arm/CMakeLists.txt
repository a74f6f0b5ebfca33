# Module arm: the two-link direct-drive arm, its integrator, joint disturbance observer, workspace
# controller and the exact models of its 1 ms loop (docs/ARM.md).
mrvs_add_module(arm
  SOURCES params.cc model.cc kinematics.cc integrator.cc simulator.cc inner_loop_model.cc response.cc
  DEPS mrvs::common Eigen3::Eigen)
target_link_libraries(mrvs_arm PRIVATE fmt::fmt)
