# Every app answers --help, --version, --check and --print-scenario on the default scenario.
foreach(app mrvs_analyze mrvs_camera mrvs_controller mrvs_run)
  add_test(NAME app.${app}.help COMMAND ${app} --help)
  set_tests_properties(app.${app}.help PROPERTIES PASS_REGULAR_EXPRESSION "usage: ${app}" LABELS app)
  add_test(NAME app.${app}.version COMMAND ${app} --version)
  set_tests_properties(app.${app}.version PROPERTIES PASS_REGULAR_EXPRESSION "^${app} ${PROJECT_VERSION}" LABELS app)
  add_test(NAME app.${app}.check COMMAND ${app} --config config/default.yaml --check
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(app.${app}.check PROPERTIES PASS_REGULAR_EXPRESSION "config/default.yaml: ok \\(default, hash [0-9a-f]+\\)" LABELS app)
  # The override and a default the file leaves out (tests/scenario/resolved_test.cc checks the values).
  add_test(NAME app.${app}.print_scenario COMMAND ${app} --config config/default.yaml --set seed=9 --print-scenario
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(app.${app}.print_scenario PROPERTIES
                       PASS_REGULAR_EXPRESSION "^name: \"default\"\nseed: 9\n.*\n  blur_sigma_px: 0\n" LABELS app)
endforeach()
# The apps that take folders rather than one scenario: --help and --version, and bad usage is exit 2.
foreach(app mrvs_sweep mrvs_compare)
  add_test(NAME app.${app}.help COMMAND ${app} --help)
  set_tests_properties(app.${app}.help PROPERTIES PASS_REGULAR_EXPRESSION "usage: ${app}" LABELS app)
  add_test(NAME app.${app}.version COMMAND ${app} --version)
  set_tests_properties(app.${app}.version PROPERTIES PASS_REGULAR_EXPRESSION "^${app} ${PROJECT_VERSION}" LABELS app)
  add_test(NAME app.${app}.no_arguments COMMAND sh -c "\"$0\"; test $? -eq 2" $<TARGET_FILE:${app}>)
  set_tests_properties(app.${app}.no_arguments PROPERTIES LABELS app)
endforeach()
# Bad usage and bad scenarios: exit code 2, one line naming the problem (the checker runs the app).
add_test(NAME app.bad_inputs COMMAND ${CMAKE_COMMAND}
         -DBIN=${PROJECT_BINARY_DIR}/bin -DSRC=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs.cmake)
set_tests_properties(app.bad_inputs PROPERTIES LABELS app TIMEOUT 300)
# The launchers start their processes as soon as they can: they load none of the heavy libraries that
# only the camera and the controller need (OpenCV, ViSP, Mesa), which cost each a few milliseconds of
# loading before the first process starts (mrvs_run --version: 5.5 ms without OpenCV, 10.8 ms with it).
foreach(app mrvs_run mrvs_sweep)
  add_test(NAME app.${app}.light_start
           COMMAND sh -c "if ldd \"$0\" | grep -E 'libopencv|libvisp|libOSMesa|libLLVM'; then exit 1; fi" $<TARGET_FILE:${app}>)
  set_tests_properties(app.${app}.light_start PROPERTIES LABELS app)
endforeach()
