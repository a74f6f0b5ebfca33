# The code's habits, checked on every test run: the layout (.clang-format) and the layering of the modules
# (a module includes only the modules it depends on).
add_test(NAME style.format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_format.sh)
set_tests_properties(style.format PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "format: ok")
add_test(NAME style.layers COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
         ${PROJECT_SOURCE_DIR})
set_tests_properties(style.layers PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "layers: ok")
