mrvs_add_module(io
  SOURCES csv.cc image_scale.cc json.cc page_script.cc png.cc svg_plot.cc video.cc
  DEPS mrvs::common nlohmann_json::nlohmann_json opencv_core opencv_imgproc Threads::Threads ZLIB::ZLIB)
target_compile_definitions(mrvs_io PRIVATE MRVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(mrvs_io PRIVATE fmt::fmt PkgConfig::X264)
