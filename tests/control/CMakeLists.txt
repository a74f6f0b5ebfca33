mrvs_add_gtest(control_test
  SOURCES params_test.cc lifting_test.cc design_test.cc controller_test.cc analysis_test.cc estimator_test.cc
          run_timing_test.cc
  DEPS mrvs_test_util mrvs::control mrvs::scenario)
# Step() must not allocate: a separate binary, because it interposes malloc for the whole process.
mrvs_add_gtest(control_alloc_test SOURCES alloc_test.cc DEPS mrvs::control mrvs_test_alloc)
# mrvs_analyze's control subcommands, run for real.
mrvs_add_gtest(control_app_test SOURCES analyze_app_test.cc DEPS mrvs_test_util mrvs::control mrvs::scenario mrvs::arm mrvs::io LABELS app)
add_dependencies(control_app_test mrvs_analyze)
