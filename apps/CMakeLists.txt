add_library(mrvs_app_common STATIC app_common.cc)
target_include_directories(mrvs_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrvs_app_common PUBLIC mrvs::scenario mrvs::summary mrvs::common mrvs::io PRIVATE fmt::fmt mrvs_warnings)
target_compile_definitions(mrvs_app_common PUBLIC MRVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Each subcommand is one .cc in its app's folder (see subcommand.h).
file(GLOB MRVS_ANALYZE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mrvs_analyze/*.cc)
mrvs_add_app(mrvs_analyze SOURCES ${MRVS_ANALYZE_SOURCES}
  DEPS mrvs_app_common mrvs::control mrvs::arm mrvs::io mrvs::pipeline mrvs::summary fmt::fmt)

file(GLOB MRVS_CAMERA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mrvs_camera/*.cc)
mrvs_add_app(mrvs_camera SOURCES ${MRVS_CAMERA_SOURCES}
  DEPS mrvs_app_common mrvs::vision mrvs::render mrvs::messaging mrvs::io mrvs::pipeline mrvs::summary fmt::fmt)

mrvs_add_app(mrvs_controller SOURCES mrvs_controller.cc
  DEPS mrvs_app_common mrvs::pipeline mrvs::summary fmt::fmt)

mrvs_add_app(mrvs_run SOURCES mrvs_run.cc
  DEPS mrvs_app_common mrvs::pipeline mrvs::summary mrvs::io fmt::fmt)

# mrvs_sweep's subcommands register themselves too (mrvs_sweep/sweep_common.h): one .cc each.
file(GLOB MRVS_SWEEP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mrvs_sweep/*.cc)
mrvs_add_app(mrvs_sweep SOURCES ${MRVS_SWEEP_SOURCES}
  DEPS mrvs::experiment mrvs::summary mrvs::io mrvs::messaging mrvs::common fmt::fmt)

mrvs_add_app(mrvs_compare SOURCES mrvs_compare/main.cc
  DEPS mrvs::summary mrvs::io mrvs::common fmt::fmt)

# The launchers' rtld-audit module (src/mrvs/common/prefault_audit.cc), built with them.
if(TARGET mrvs_prefault)
  add_dependencies(mrvs_run mrvs_prefault)
  add_dependencies(mrvs_sweep mrvs_prefault)
endif()
