mrvs_add_gtest(experiment_test SOURCES sweep_test.cc sweep_figures_test.cc sweep_plan_test.cc sweep_collect_test.cc DEPS mrvs_test_util mrvs::experiment)
