mrvs_add_gtest(messaging_test SOURCES bus_test.cc log_recorder_test.cc udpm_receiver_test.cc DEPS mrvs::messaging mrvs_test_util)
