mrvs_add_gtest(render_test SOURCES scene_renderer_test.cc DEPS mrvs::render mrvs::vision opencv_imgproc)
