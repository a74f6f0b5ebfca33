mrvs_add_gtest(vision_test
  SOURCES params_test.cc camera_model_test.cc feature_params_test.cc extractor_test.cc noise_test.cc
  DEPS mrvs_test_util mrvs::vision mrvs::render mrvs::scenario opencv_imgproc)

# Runs the mrvs_camera binary (built first) from the source tree.
mrvs_add_gtest(camera_snapshot_test SOURCES snapshot_test.cc
  DEPS mrvs_test_util mrvs::render mrvs::vision mrvs::scenario mrvs::io opencv_imgcodecs LABELS app)
add_dependencies(camera_snapshot_test mrvs_camera)
