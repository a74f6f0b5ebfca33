# The documents against the program: docs/SCENARIO.md's tables name every key the loader writes, with its
# default.
add_test(NAME docs.scenario_keys COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scenario_keys.py
         $<TARGET_FILE_DIR:mrvs_run> ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.scenario_keys PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "scenario keys: ok")
