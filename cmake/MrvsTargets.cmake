# mrvs_add_module(NAME SOURCES ... DEPS ...): one library per module, aliased mrvs::NAME.
# Each module exports an include folder of its own, build/include/NAME, holding only mrvs/NAME (a link to
# the module's source folder): code sees the headers "mrvs/x/..." of the modules it links and no others, so
# the compiler refuses an include of a module above (scripts/check_layers.py says which rule it breaks).
function(mrvs_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(mrvs_${name} ${ARG_SOURCES})
  add_library(mrvs::${name} ALIAS mrvs_${name})
  set_target_properties(mrvs_${name} PROPERTIES EXPORT_NAME ${name})  # mrvs::NAME after find_package(mrvs)
  set_property(GLOBAL APPEND PROPERTY MRVS_MODULES mrvs_${name})  # installed by cmake/MrvsInstall.cmake
  set(include_dir ${PROJECT_BINARY_DIR}/include/${name})
  file(MAKE_DIRECTORY ${include_dir}/mrvs)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${include_dir}/mrvs/${name} SYMBOLIC)
  target_include_directories(mrvs_${name} PUBLIC $<BUILD_INTERFACE:${include_dir}>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(mrvs_${name} PUBLIC ${ARG_DEPS} PRIVATE mrvs_warnings)
endfunction()

# mrvs_add_app(NAME SOURCES ... DEPS ...): a binary in apps/, placed in build/bin.
function(mrvs_add_app name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} mrvs_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

# mrvs_add_gtest(NAME SOURCES ... DEPS ... [LABELS ...]): one GoogleTest binary, its tests
# registered one by one with ctest, run from the source tree so config/ paths resolve.
function(mrvs_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock mrvs_warnings)
  target_compile_definitions(${name} PRIVATE MRVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             MRVS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
                       DISCOVERY_TIMEOUT 60)
endfunction()
include(GoogleTest)
