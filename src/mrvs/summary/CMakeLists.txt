# run_folder.json, the table of a run folder's files (and of a sweep folder's: sweep_folder.h), is read at
# configure time into the library (and again whenever it changes), so that the C++ and the page script name
# the files from one table.
set(run_folder_json ${PROJECT_SOURCE_DIR}/scripts/plot/run_folder.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${run_folder_json})
file(READ ${run_folder_json} MRVS_RUN_FOLDER_TABLE)
configure_file(run_folder_table.cc.in ${CMAKE_CURRENT_BINARY_DIR}/run_folder_table.cc @ONLY)

mrvs_add_module(summary
  SOURCES compare_figures.cc metrics.cc run_folder.cc run_summary.cc sweep_folder.cc ${CMAKE_CURRENT_BINARY_DIR}/run_folder_table.cc
  DEPS mrvs::io mrvs::common)
target_link_libraries(mrvs_summary PRIVATE fmt::fmt)
