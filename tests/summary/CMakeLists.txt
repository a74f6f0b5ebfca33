mrvs_add_gtest(summary_test SOURCES run_summary_test.cc DEPS mrvs::summary)
