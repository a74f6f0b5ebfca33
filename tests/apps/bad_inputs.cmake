# Runs every app with bad usage and bad scenarios; each must exit 2 with exactly one line on stderr
# that names the problem. Invoked by ctest as: cmake -DBIN=... -DSRC=... -P bad_inputs.cmake
set(apps mrvs_analyze mrvs_camera mrvs_controller mrvs_run)
set(failures 0)
set(tmp ${CMAKE_CURRENT_BINARY_DIR}/bad_inputs_tmp)
file(MAKE_DIRECTORY ${tmp})
file(WRITE ${tmp}/syntax.yaml "name: x\nplant: {kp: 1\n")

function(expect app expected_rc pattern)
  execute_process(COMMAND ${BIN}/${app} ${ARGN} WORKING_DIRECTORY ${SRC}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(REGEX MATCHALL "\n" newlines "${err}")
  list(LENGTH newlines nlines)
  if(NOT rc EQUAL ${expected_rc} OR NOT err MATCHES "${pattern}" OR NOT nlines EQUAL 1)
    message(SEND_ERROR "${app} ${ARGN}: rc=${rc} (want ${expected_rc}), stderr lines=${nlines} (want 1), stderr='${err}' (want /${pattern}/)")
  endif()
endfunction()

foreach(app ${apps})
  set(sub "")
  if(app STREQUAL "mrvs_analyze")
    set(sub simulate)
  elseif(app STREQUAL "mrvs_camera")
    set(sub snapshot)
  endif()
  expect(${app} 2 "^${app}: error: unknown option '--bogus'" ${sub} --bogus)
  expect(${app} 2 "^${app}: error: config/missing.yaml: cannot open the scenario file" --config config/missing.yaml --check)
  expect(${app} 2 "^${app}: error: ${tmp}/syntax.yaml:3:1: YAML syntax error" --config ${tmp}/syntax.yaml --check)
  expect(${app} 2 "^${app}: error: config/default.yaml: timing.input_period_sec = 0.015 must divide timing.output_period_sec = 0.04"
         --config config/default.yaml --set timing.input_period_sec=0.015 --check)
  expect(${app} 2 "^${app}: error: config/default.yaml: plant.kq is not a known key"
         --config config/default.yaml --set plant.kq=1 --check)
  expect(${app} 2 "^${app}: error: --set plant.kp: expected key.path=value"
         --config config/default.yaml --set plant.kp --check)
endforeach()

# A scenario whose controller cannot be designed is a bad scenario too: the launcher and the controller
# process refuse it before anything runs (the camera does not design a controller).
foreach(app mrvs_run mrvs_controller)
  expect(${app} 2 "^${app}: error: config/default.yaml: controller.switch_time_sec = 0.2 is too early"
         --config config/default.yaml --set controller.switch_time_sec=0.2 --check)
  expect(${app} 2 "^${app}: error: config/default.yaml: controller.switch_time_sec = 0.2 is too early"
         --config config/default.yaml --set controller.switch_time_sec=0.2 --out ${tmp}/never)
endforeach()
if(EXISTS ${tmp}/never/summary.json)
  message(SEND_ERROR "a refused scenario still wrote outputs")
endif()
