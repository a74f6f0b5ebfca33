mrvs_add_module(experiment
  SOURCES sweep.cc
  DEPS mrvs::scenario mrvs::control mrvs::io mrvs::common yaml-cpp)
