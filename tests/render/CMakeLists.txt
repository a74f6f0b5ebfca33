mrvs_add_gtest(render_test SOURCES scene_renderer_test.cc DEPS mrvs_test_util mrvs::render mrvs::vision opencv_imgproc)

# What Render() allocates: a separate binary, because it counts every allocation of its process.
mrvs_add_gtest(render_alloc_test SOURCES alloc_test.cc DEPS mrvs::render mrvs::vision mrvs_test_alloc)
