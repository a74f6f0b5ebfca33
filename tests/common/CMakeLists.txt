mrvs_add_gtest(common_test SOURCES param_error_test.cc yaml_reader_test.cc cli_test.cc process_test.cc worker_test.cc DEPS mrvs_test_util mrvs::common)
