# Module vision: the camera model of eq (27) and the feature extraction backends (OpenCV, ViSP vpDot2).
mrvs_add_module(vision
  SOURCES camera_model.cc blob_census.cc opencv_extractor.cc feature.cc
  DEPS mrvs::common Eigen3::Eigen opencv_core opencv_imgproc)

# ViSP 3.5's headers are not valid C++20 (vpArray2D's constructors are written as template-ids), so the one
# file that includes them is compiled as C++17; no ViSP header reaches the module's public headers.
add_library(mrvs_vision_visp OBJECT visp_dot2_extractor.cc)
set_target_properties(mrvs_vision_visp PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
target_include_directories(mrvs_vision_visp PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(mrvs_vision_visp PRIVATE mrvs_warnings mrvs::common opencv_core opencv_imgproc
                                               visp_core visp_blob)
target_sources(mrvs_vision PRIVATE $<TARGET_OBJECTS:mrvs_vision_visp>)
target_link_libraries(mrvs_vision PRIVATE visp_core visp_blob)
