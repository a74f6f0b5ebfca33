# The installed package: cmake --install, examples/ built against it, the installed apps (in a private
# network namespace: the app test runs LCM).
add_test(NAME package.install_and_example
         COMMAND ${PROJECT_SOURCE_DIR}/tests/e2e/netns.sh bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package.install_and_example PROPERTIES LABELS e2e TIMEOUT 600 RUN_SERIAL TRUE
                     PASS_REGULAR_EXPRESSION "install_test: ok")
