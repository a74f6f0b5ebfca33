mrvs_add_gtest(scenario_test SOURCES loader_test.cc target_test.cc DEPS mrvs::scenario)
