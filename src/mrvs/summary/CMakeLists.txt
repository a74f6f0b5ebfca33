mrvs_add_module(summary
  SOURCES compare_figures.cc metrics.cc run_summary.cc
  DEPS mrvs::io mrvs::common)
target_link_libraries(mrvs_summary PRIVATE fmt::fmt)
