mrvs_add_gtest(scenario_test SOURCES camera_identity_test.cc loader_test.cc resolved_test.cc target_test.cc
  DEPS mrvs_test_util mrvs::scenario)
