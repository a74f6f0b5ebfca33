mrvs_add_gtest(common_test SOURCES yaml_reader_test.cc cli_test.cc DEPS mrvs::common)
