mrvs_add_gtest(arm_test
  SOURCES kinematics_test.cc model_test.cc integrator_test.cc simulator_test.cc inner_loop_model_test.cc
          response_test.cc params_test.cc
  DEPS mrvs_test_util mrvs::arm mrvs::scenario)

# The app itself, for real, on the default scenario.
add_test(NAME app.mrvs_analyze.arm_response COMMAND ${CMAKE_COMMAND}
         -DBIN=${PROJECT_BINARY_DIR}/bin -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/arm_response_out
         -P ${CMAKE_CURRENT_SOURCE_DIR}/arm_response_app.cmake)
set_tests_properties(app.mrvs_analyze.arm_response PROPERTIES LABELS app TIMEOUT 120)

# Step() must not allocate: a separate binary, because it counts every allocation of its process.
mrvs_add_gtest(arm_alloc_test SOURCES alloc_test.cc DEPS mrvs::arm mrvs_test_alloc)
