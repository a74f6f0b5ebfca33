mrvs_add_gtest(common_test SOURCES param_error_test.cc yaml_reader_test.cc cli_test.cc launcher_test.cc folder_lock_test.cc process_test.cc worker_test.cc
  prefault_test.cc DEPS mrvs_test_util mrvs::common)

# prefault_test.cc's probe: a library with an untouched .bss, and a program that loads it and counts the
# area's resident pages.
add_library(mrvs_prefault_probe_lib MODULE prefault_probe_lib.cc)
set_target_properties(mrvs_prefault_probe_lib PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_executable(mrvs_prefault_probe prefault_probe.cc)
target_link_libraries(mrvs_prefault_probe PRIVATE ${CMAKE_DL_LIBS} mrvs_warnings)
set_target_properties(mrvs_prefault_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_dependencies(common_test mrvs_prefault_probe mrvs_prefault_probe_lib)
if(TARGET mrvs_prefault)
  add_dependencies(common_test mrvs_prefault)
endif()
