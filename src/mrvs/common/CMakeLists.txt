# git describe of the source tree, refreshed at every build (cmake/GitDescribe.cmake).
set(MRVS_GIT_DESCRIBE_CC ${CMAKE_CURRENT_BINARY_DIR}/git_describe.cc)
add_custom_target(mrvs_git_describe
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${MRVS_GIT_DESCRIBE_CC} -P ${PROJECT_SOURCE_DIR}/cmake/GitDescribe.cmake
  BYPRODUCTS ${MRVS_GIT_DESCRIBE_CC}
  COMMENT "" VERBATIM)
mrvs_add_module(common
  SOURCES error.cc format.cc param_error.cc yaml_reader.cc cli.cc process.cc ${MRVS_GIT_DESCRIBE_CC}
  DEPS Eigen3::Eigen yaml-cpp)
add_dependencies(mrvs_common mrvs_git_describe)
target_compile_definitions(mrvs_common PRIVATE MRVS_VERSION="${PROJECT_VERSION}")
target_link_libraries(mrvs_common PRIVATE fmt::fmt)
