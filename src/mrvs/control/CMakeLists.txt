mrvs_add_module(control
  SOURCES params.cc
  DEPS mrvs::common Eigen3::Eigen)
