mrvs_add_module(common
  SOURCES error.cc format.cc yaml_reader.cc cli.cc process.cc
  DEPS Eigen3::Eigen yaml-cpp)
target_compile_definitions(mrvs_common PRIVATE MRVS_VERSION="${PROJECT_VERSION}")
