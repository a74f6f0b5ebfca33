mrvs_add_gtest(io_test SOURCES csv_test.cc image_scale_test.cc json_test.cc page_script_test.cc png_test.cc svg_plot_test.cc video_test.cc DEPS mrvs_test_util mrvs::io opencv_videoio
  opencv_imgcodecs)
