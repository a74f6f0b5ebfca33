mrvs_add_module(experiment
  SOURCES sweep.cc sweep_collect.cc sweep_figures.cc sweep_plan.cc
  DEPS mrvs::scenario mrvs::control mrvs::summary mrvs::io mrvs::common yaml-cpp)
target_link_libraries(mrvs_experiment PRIVATE fmt::fmt)
