# Unit tests mirror src/mrvs/<module>; e2e/ holds the multi-process runs. Every test runs from the source
# tree, so config/ paths resolve as they do for a user.
file(GLOB MRVS_TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${MRVS_TEST_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
