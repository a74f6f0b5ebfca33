mrvs_add_gtest(pipeline_test SOURCES lcm_link_test.cc DEPS mrvs::pipeline)
