mrvs_add_gtest(pipeline_test SOURCES lcm_link_test.cc camera_server_test.cc frame_stepper_test.cc run_figures_test.cc world_video_test.cc scheduling_test.cc DEPS mrvs_test_util mrvs::pipeline)
