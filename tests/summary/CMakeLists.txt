mrvs_add_gtest(summary_test SOURCES run_summary_test.cc metrics_test.cc compare_figures_test.cc run_folder_test.cc sweep_folder_test.cc DEPS mrvs_test_util mrvs::summary)
