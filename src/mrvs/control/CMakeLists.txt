mrvs_add_module(control
  SOURCES params.cc run_timing.cc linalg.cc lifting.cc disturbance.cc visual_axis.cc observer.cc design.cc controller.cc
          analysis.cc
  DEPS mrvs::common Eigen3::Eigen)
target_link_libraries(mrvs_control PRIVATE fmt::fmt)
