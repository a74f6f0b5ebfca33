mrvs_add_module(io
  SOURCES csv.cc json.cc plot.cc
  DEPS mrvs::common)
target_compile_definitions(mrvs_io PRIVATE MRVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
