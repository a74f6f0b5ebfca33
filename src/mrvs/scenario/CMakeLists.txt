mrvs_add_module(scenario
  SOURCES camera_identity.cc keys.cc loader.cc target.cc
  DEPS mrvs::common mrvs::control mrvs::arm mrvs::vision Eigen3::Eigen yaml-cpp)
target_link_libraries(mrvs_scenario PRIVATE fmt::fmt)
