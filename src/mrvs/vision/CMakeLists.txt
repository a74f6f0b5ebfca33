# Module vision: the camera model of eq (27) and the feature extraction backends (OpenCV, ViSP vpDot2).
# ViSP stays private: no ViSP header reaches the module's public headers.
mrvs_add_module(vision
  SOURCES params.cc camera_model.cc blob_census.cc opencv_extractor.cc feature.cc visp_dot2_extractor.cc
  DEPS mrvs::common Eigen3::Eigen opencv_core opencv_imgproc)
target_link_libraries(mrvs_vision PRIVATE visp_core visp_blob fmt::fmt)
