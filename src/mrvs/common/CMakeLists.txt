# git describe of the source tree, refreshed at every build (cmake/GitDescribe.cmake).
set(MRVS_GIT_DESCRIBE_CC ${CMAKE_CURRENT_BINARY_DIR}/git_describe.cc)
add_custom_target(mrvs_git_describe
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${MRVS_GIT_DESCRIBE_CC} -P ${PROJECT_SOURCE_DIR}/cmake/GitDescribe.cmake
  BYPRODUCTS ${MRVS_GIT_DESCRIBE_CC}
  COMMENT "" VERBATIM)
mrvs_add_module(common
  SOURCES error.cc format.cc param_error.cc yaml_reader.cc cli.cc folder_lock.cc launcher.cc process.cc ${MRVS_GIT_DESCRIBE_CC}
  DEPS Eigen3::Eigen yaml-cpp)
add_dependencies(mrvs_common mrvs_git_describe)
target_compile_definitions(mrvs_common PRIVATE MRVS_VERSION="${PROJECT_VERSION}")
target_link_libraries(mrvs_common PRIVATE fmt::fmt)

# mrvs_prefault.so, the rtld-audit module that mrvs_run and mrvs_sweep name in LD_AUDIT for the processes
# they start (prefault_audit.cc; process.h PrefaultLibrariesInChildren): freestanding, so neither the
# project's warnings target (which carries the sanitizers) nor a libc; in libexec/mrvs, which the launchers
# find as <bin>/../libexec/mrvs, in the build tree and installed alike.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64|aarch64|arm64)$")
  add_library(mrvs_prefault MODULE prefault_audit.cc)
  set_target_properties(mrvs_prefault PROPERTIES PREFIX "" OUTPUT_NAME mrvs_prefault
                                                 LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/libexec/mrvs)
  target_compile_options(mrvs_prefault PRIVATE -ffreestanding -fno-exceptions -fno-rtti -fno-stack-protector
                                               -Wall -Wextra -Werror)
  target_link_options(mrvs_prefault PRIVATE -nostdlib -Wl,-z,defs)
  install(TARGETS mrvs_prefault LIBRARY DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/mrvs)
endif()
