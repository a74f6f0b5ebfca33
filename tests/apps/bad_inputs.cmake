# Runs every app with bad usage and bad scenarios; each must exit 2 with exactly one line on stderr
# that names the problem. Invoked by ctest as: cmake -DBIN=... -DSRC=... -P bad_inputs.cmake
set(apps mrvs_analyze mrvs_camera mrvs_controller mrvs_run)
set(failures 0)
set(tmp ${CMAKE_CURRENT_BINARY_DIR}/bad_inputs_tmp)
file(MAKE_DIRECTORY ${tmp})
file(WRITE ${tmp}/syntax.yaml "name: x\nplant: {kp: 1\n")

# Inputs made here at run time: a directory, a FIFO without a writer, a file over the 1 MiB limit,
# repeated and non-scalar keys, a scenario that is a list.
file(REMOVE ${tmp}/fifo.yaml)
execute_process(COMMAND mkfifo ${tmp}/fifo.yaml RESULT_VARIABLE mkfifo_rc)
if(NOT mkfifo_rc EQUAL 0)
  message(SEND_ERROR "mkfifo ${tmp}/fifo.yaml failed: ${mkfifo_rc}")
endif()
string(REPEAT "x" 1048576 padding)
file(WRITE ${tmp}/big.yaml "name: big\n# ${padding}\n")
file(SIZE ${tmp}/big.yaml big_bytes)
file(WRITE ${tmp}/dup_key.yaml "name: x\nplant:\n  kp: 900\n  kp: -5\n")
file(READ ${SRC}/config/default.yaml default_text)
file(WRITE ${tmp}/dup_section.yaml "${default_text}plant:\n  kp: 1\n")
string(REGEX MATCHALL "\n" default_lines "${default_text}")
list(LENGTH default_lines dup_line)
math(EXPR dup_line "${dup_line} + 1")
file(WRITE ${tmp}/key.yaml "? [a, b]\n: 1\n")
file(WRITE ${tmp}/list.yaml "- 1\n- 2\n")
string(REPEAT "a" 60 a60)
string(REPEAT "a" 56 a56)
string(REPEAT "a" 100000 long_name)
string(REPEAT "a" 300 long_folder)
string(REPEAT "0, " 10000 zeros)
foreach(k RANGE 1 51)
  list(APPEND harmonics51 ${k})
endforeach()
string(JOIN ", " harmonics51 ${harmonics51})
string(REPEAT "-1, " 1000 poles)
string(REPEAT "{k: 1, amplitude_m: [0.001, 0]}, " 100 terms101)
string(APPEND terms101 "{k: 1, amplitude_m: [0.001, 0]}")

# Every run has a time limit: an input that made an app block or run would fail here instead of hanging.
function(expect app expected_rc pattern)
  execute_process(COMMAND ${BIN}/${app} ${ARGN} WORKING_DIRECTORY ${SRC} TIMEOUT 60
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(REGEX MATCHALL "\n" newlines "${err}")
  list(LENGTH newlines nlines)
  string(STRIP "${err}" line)  # so that a pattern may end with $
  if(NOT rc EQUAL ${expected_rc} OR NOT line MATCHES "${pattern}" OR NOT nlines EQUAL 1)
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
  expect(${app} 2 "^${app}: error: ${tmp}/syntax.yaml:3:1: YAML syntax error" --config ${tmp}/syntax.yaml --check)
  expect(${app} 2 "^${app}: error: config/default.yaml: timing.input_period_sec = 0.015 must divide output_period_sec = 0.04"
         --config config/default.yaml --set timing.input_period_sec=0.015 --check)
  # The parameter structs' own rules (their IsValid), reported at the key with the value as written.
  expect(${app} 2 "^${app}: error: config/default.yaml: controller.switch_time_sec = -1 must be non-negative$"
         --config config/default.yaml --set controller.switch_time_sec=-1 --check)
  expect(${app} 2 "^${app}: error: config/default.yaml: arm.nominal_inertia_scale = 2e1 must lie in \\[0.1, 10\\]$"
         --config config/default.yaml --set arm.nominal_inertia_scale=2e1 --check)
  expect(${app} 2 "^${app}: error: config/default.yaml: plant.kq is not a known key"
         --config config/default.yaml --set plant.kq=1 --check)
  expect(${app} 2 "^${app}: error: --set plant.kp: expected key.path=value"
         --config config/default.yaml --set plant.kp --check)

  # The scenario file: a regular file of at most 1 MiB, refused with the reason before it is read.
  expect(${app} 2 "^${app}: error: config/missing.yaml: cannot open the scenario file: No such file or directory$"
         --config config/missing.yaml --check)
  expect(${app} 2 "^${app}: error: ${tmp}: the scenario file must be a regular file, not a directory$"
         --config ${tmp} --check)
  expect(${app} 2 "^${app}: error: ${tmp}/fifo.yaml: the scenario file must be a regular file, not a FIFO$"
         --config ${tmp}/fifo.yaml --check)
  expect(${app} 2 "^${app}: error: /dev/zero: the scenario file must be a regular file, not a character device$"
         --config /dev/zero --check)
  expect(${app} 2 "^${app}: error: ${tmp}/big.yaml: the scenario file has ${big_bytes} bytes, more than the limit of 1048576 bytes \\(1 MiB\\)$"
         --config ${tmp}/big.yaml --check)
  # Keys: each once per map, and scalars; positions are line:column.
  expect(${app} 2 "^${app}: error: ${tmp}/dup_key.yaml:4:3: duplicate key plant.kp \\(first given at line 3, column 3\\)$"
         --config ${tmp}/dup_key.yaml --check)
  expect(${app} 2 "^${app}: error: ${tmp}/dup_section.yaml:${dup_line}:1: duplicate key plant \\(first given at line 8, column 1\\)$"
         --config ${tmp}/dup_section.yaml --check)
  expect(${app} 2 "^${app}: error: ${tmp}/key.yaml:1:3: key \\[a, b\\] at the top level must be a scalar$"
         --config ${tmp}/key.yaml --check)
  # Malformed --set paths.
  expect(${app} 2 "^${app}: error: --set plant.kp.=900: the key path 'plant.kp.' ends with a dot$"
         --config config/default.yaml --set plant.kp.=900 --check)
  expect(${app} 2 "^${app}: error: --set .plant.kp=900: the key path '.plant.kp' starts with a dot$"
         --config config/default.yaml --set .plant.kp=900 --check)
  expect(${app} 2 "^${app}: error: --set plant..kp=900: empty key in 'plant..kp'$"
         --config config/default.yaml --set plant..kp=900 --check)
  expect(${app} 2 "^${app}: error: ${tmp}/list.yaml: --set a.b=1: the scenario must be a map of keys, not \\[1, 2\\]$"
         --config ${tmp}/list.yaml --set a.b=1 --check)
  expect(${app} 2 "^${app}: error: config/default.yaml: --set name.x=1: name = default must be a map of keys to set name.x$"
         --config config/default.yaml --set name.x=1 --check)
  # Flags with one value: given once, not empty, not another option.
  expect(${app} 2 "^${app}: error: --config is given more than once; see --help$"
         ${sub} --config config/default.yaml --config config/paper_fig8.yaml --check)
  expect(${app} 2 "^${app}: error: --config needs a value; see --help$" ${sub} --config --check)
  expect(${app} 2 "^${app}: error: --config needs a non-empty value; see --help$" ${sub} --config= --check)
  # A value with a line break still gives one line.
  expect(${app} 2 "^${app}: error: config/default.yaml: name = a\\\\nb must use only letters"
         --config config/default.yaml "--set=name=\"a\\nb\"" --check)

  # Limits (docs/SCENARIO.md, "Limits").
  set(d "^${app}: error: config/default.yaml: ")
  expect(${app} 2 "${d}duration_sec = 1e9 must be at most 3600$" --config config/default.yaml --set duration_sec=1e9 --check)
  expect(${app} 2 "${d}duration_sec = 3600 gives duration_sec / timing.arm_period_sec = 36000000 arm steps, more than the limit of 10000000$"
         --config config/default.yaml --set duration_sec=3600 --set timing.arm_period_sec=0.0001 --check)
  expect(${app} 2 "${d}timing.arm_period_sec = 1e-9 gives output_period_sec / arm_period_sec = 40000000 arm steps per frame, more than the limit of 10000000$"
         --config config/default.yaml --set timing.arm_period_sec=1e-9 --check)
  expect(${app} 2 "${d}timing.input_period_sec = 0.0004 gives N = output_period_sec / input_period_sec = 100, more than the limit of 50$"
         --config config/default.yaml --set timing.input_period_sec=0.0004 --set timing.arm_period_sec=0.0004 --check)
  expect(${app} 2 "${d}controller.base_period_sec = 1e12 must be at most 60$"
         --config config/default.yaml --set controller.base_period_sec=1e12 --check)
  expect(${app} 2 "${d}controller.base_period_sec = 60 gives the Nyquist order base_period_sec / \\(2 timing.output_period_sec\\) = 1500, more than the limit of 1000$"
         --config config/default.yaml --set controller.base_period_sec=60 --set timing.output_period_sec=0.02 --check)
  expect(${app} 2 "${d}controller.harmonics = \\[1, 2, .* must list at most 50 entries \\(it lists 51\\)$"
         --config config/default.yaml "--set=controller.harmonics=[${harmonics51}]" --check)
  expect(${app} 2 "${d}controller.regulator_poles_rad_per_sec = \\[-1, -1, .* must list at most 1000 entries \\(it lists 1001\\)$"
         --config config/default.yaml "--set=controller.regulator_poles_rad_per_sec=[${poles}-1]" --check)
  expect(${app} 2 "${d}target.terms = \\[{k: 1, amplitude_m: \\[0.001, 0\\]}, .* must list at most 100 entries \\(it lists 101\\)$"
         --config config/default.yaml --set target.type=harmonics --set target.radius_m=~ "--set=target.terms=[${terms101}]" --check)
  expect(${app} 2 "${d}faults.drop_frames = \\[0, 0, .* must list at most 10000 entries \\(it lists 10001\\)$"
         --config config/default.yaml "--set=faults.drop_frames=[${zeros}0]" --check)
  expect(${app} 2 "${d}faults.drop_frames = \\[250\\] must hold frame indices below the number of frames duration_sec / timing.output_period_sec = 250$"
         --config config/default.yaml "--set=faults.drop_frames=[250]" --check)
  expect(${app} 2 "${d}analysis.settle_time_sec = 1e9 must be at most 3600$"
         --config config/default.yaml --set analysis.settle_time_sec=1e9 --check)
  expect(${app} 2 "${d}analysis.error_ratio_orders = \\[700\\] needs \\(analysis.settle_time_sec \\+ k controller.base_period_sec\\) / timing.input_period_sec = 21001000 input periods of simulation for k = 700, more than the limit of 10000000$"
         --config config/default.yaml --set controller.base_period_sec=60 --set timing.input_period_sec=0.002
         "--set=analysis.error_ratio_orders=[700]" --check)
  expect(${app} 2 "${d}analysis.frequency_points = 100001 must lie in \\[2, 100000\\]$"
         --config config/default.yaml --set analysis.frequency_points=100001 --check)
  expect(${app} 2 "${d}name = ${a60}\\.\\.\\. \\(100000 characters\\) must be at most 100 characters long \\(it names the output folder\\)$"
         --config config/default.yaml --set name=${long_name} --check)
  expect(${app} 2 "${d}camera.width_px = 4097 must lie in \\[16, 4096\\]$"
         --config config/default.yaml --set camera.width_px=4097 --check)
  expect(${app} 2 "${d}camera.height_px = 4097 must lie in \\[16, 4096\\]$"
         --config config/default.yaml --set camera.height_px=4097 --check)
  expect(${app} 2 "${d}camera.supersampling = 9 must lie in \\[1, 8\\]$"
         --config config/default.yaml --set camera.supersampling=9 --check)
  expect(${app} 2 "${d}output.dir = out/${a56}\\.\\.\\. \\(304 characters\\) must not hold a folder name longer than 255 characters$"
         --config config/default.yaml --set output.dir=out/${long_folder} --check)
  expect(${app} 2 "^${app}: error: --out out/${a56}\\.\\.\\. \\(304 characters\\) must not hold a folder name longer than 255 characters$"
         --config config/default.yaml --out out/${long_folder} --check)
endforeach()

# A scenario whose controller cannot be designed is a bad scenario too: the launcher and the controller
# process refuse it before anything runs (the camera does not design a controller).
foreach(app mrvs_run mrvs_controller)
  expect(${app} 2 "^${app}: error: config/default.yaml: switch_time_sec = 0.2 is too early"
         --config config/default.yaml --set controller.switch_time_sec=0.2 --check)
  expect(${app} 2 "^${app}: error: config/default.yaml: switch_time_sec = 0.2 is too early"
         --config config/default.yaml --set controller.switch_time_sec=0.2 --out ${tmp}/never)
endforeach()
# A scenario over a limit is refused before anything runs, not only by --check.
expect(mrvs_run 2 "^mrvs_run: error: config/default.yaml: duration_sec = 1e9 must be at most 3600$"
       --config config/default.yaml --set duration_sec=1e9 --out ${tmp}/never)
expect(mrvs_controller 2 "^mrvs_controller: error: config/default.yaml: duration_sec = 1e9 must be at most 3600$"
       --config config/default.yaml --set duration_sec=1e9 --out ${tmp}/never)
expect(mrvs_analyze 2 "^mrvs_analyze: error: config/default.yaml: controller.base_period_sec = 1e12 must be at most 60$"
       error-ratio --config config/default.yaml --set controller.base_period_sec=1e12 --out ${tmp}/never)
expect(mrvs_analyze 2 "^mrvs_analyze: error: ${tmp}/fifo.yaml: the scenario file must be a regular file, not a FIFO$"
       simulate --config ${tmp}/fifo.yaml --out ${tmp}/never)
if(EXISTS ${tmp}/never/summary.json OR EXISTS ${tmp}/never/error_ratio.csv OR EXISTS ${tmp}/never/errors.csv)
  message(SEND_ERROR "a refused scenario still wrote outputs")
endif()
file(REMOVE ${tmp}/fifo.yaml)

# The bus: URLs that cannot carry a run, bad run ids and camera modes, a log that cannot be written;
# refused before anything runs, --check included.
foreach(app mrvs_run mrvs_controller mrvs_camera)
  set(sub "")
  if(app STREQUAL "mrvs_camera")
    set(sub serve)
  endif()
  expect(${app} 2 "^${app}: error: --lcm-url memq://: memq:// carries messages only inside one process"
         ${sub} --config config/default.yaml --lcm-url memq:// --out ${tmp}/never)
  expect(${app} 2 "^${app}: error: --lcm-url garbage://x: unsupported; use udpm://GROUP:PORT\\?ttl=N \\(UDP multicast\\) or leave it out for LCM's default$"
         ${sub} --config config/default.yaml --lcm-url garbage://x --out ${tmp}/never)
endforeach()
expect(mrvs_controller 2 "^mrvs_controller: error: --run-id 'A.B': must be 1 to 32 characters of a-z and 0-9$"
       --config config/default.yaml --run-id A.B --check)
expect(mrvs_camera 2 "^mrvs_camera: error: --run-id 'x_y': must be 1 to 32 characters of a-z and 0-9$"
       serve --config config/default.yaml --run-id x_y --out ${tmp}/never)
expect(mrvs_run 2 "^mrvs_run: error: --camera remote: must be local, external or attached$"
       --config config/default.yaml --camera remote --check)
expect(mrvs_run 2 "^mrvs_run: error: --camera attached needs the run id its worker serves \\(--run-id\\)$"
       --config config/default.yaml --camera attached --check)
expect(mrvs_run 2 "^mrvs_run: error: --run-id goes with --camera attached \\(otherwise each run makes its own\\)$"
       --config config/default.yaml --run-id abc --check)
expect(mrvs_controller 2 "^mrvs_controller: error: --camera attached needs the run's --run-id$"
       --config config/default.yaml --camera attached --check)
# --loop-fd (mrvs_run's word that the loop has begun): a descriptor that is open, above 2.
expect(mrvs_controller 2 "^mrvs_controller: error: --loop-fd 900: not an open file descriptor above 2$"
       --config config/default.yaml --loop-fd 900 --check)
expect(mrvs_controller 2 "^mrvs_controller: error: --loop-fd 1: not an open file descriptor above 2$"
       --config config/default.yaml --loop-fd 1 --check)
expect(mrvs_controller 2 "^mrvs_controller: error: --loop-fd x3: not an open file descriptor above 2$"
       --config config/default.yaml --loop-fd x3 --check)
expect(mrvs_camera 2 "^mrvs_camera: error: --config FILE is required; see --help$" serve --out ${tmp}/never)
# mrvs_camera worker (mrvs_sweep's camera per slot) takes its runs on standard input: a line that is not a
# request is refused, naming it; end of input ends it with 0 (in neither case is the bus set up).
file(WRITE ${tmp}/worker_bad.txt "serve\tabc\n")
execute_process(COMMAND ${BIN}/mrvs_camera worker INPUT_FILE ${tmp}/worker_bad.txt
                TIMEOUT 60 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(STRIP "${err}" line)
if(NOT rc EQUAL 2 OR NOT line MATCHES "^mrvs_camera: error: worker: not a request: 'serve\\\\tabc' \\(expected serve<TAB>RUN_ID<TAB>SCENARIO_FILE<TAB>OUT_DIR\\)$")
  message(SEND_ERROR "mrvs_camera worker with a bad line: rc=${rc} stderr='${err}'")
endif()
file(WRITE ${tmp}/worker_empty.txt "")
execute_process(COMMAND ${BIN}/mrvs_camera worker INPUT_FILE ${tmp}/worker_empty.txt
                TIMEOUT 60 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT err STREQUAL "")
  message(SEND_ERROR "mrvs_camera worker at end of input: rc=${rc} stderr='${err}'")
endif()
# A renderer library that cannot be opened (MRVS_OSMESA_LIBRARY names the library instead of libOSMesa.so.8):
# one line naming it and the package, exit 1, no image.
execute_process(COMMAND ${CMAKE_COMMAND} -E env MRVS_OSMESA_LIBRARY=${tmp}/no/libOSMesa.so.8
                        ${BIN}/mrvs_camera snapshot --config config/default.yaml --p_WC 0.3,0.4 --p_WO 0.3,0.4
                        --out ${tmp}/no_osmesa.png
                WORKING_DIRECTORY ${SRC} TIMEOUT 60 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(STRIP "${err}" line)
string(REGEX MATCHALL "\n" newlines "${err}")
list(LENGTH newlines nlines)
if(NOT rc EQUAL 1 OR NOT nlines EQUAL 1 OR EXISTS ${tmp}/no_osmesa.png OR NOT line MATCHES
   "^mrvs_camera: error: renderer: cannot open ${tmp}/no/libOSMesa.so.8 \\(Debian package libosmesa6\\): .*No such file")
  message(SEND_ERROR "mrvs_camera without its renderer library: rc=${rc} stderr='${err}'")
endif()
expect(mrvs_run 2 "^mrvs_run: error: --lcm-log ${tmp}/no/such/folder/x.lcmlog: cannot be written: no folder ${tmp}/no/such/folder$"
       --config config/default.yaml --lcm-log ${tmp}/no/such/folder/x.lcmlog --check)
expect(mrvs_run 2 "^mrvs_run: error: --lcm-log ${tmp}: cannot be written: it is a folder$"
       --config config/default.yaml --lcm-log ${tmp} --out ${tmp}/never)
if(EXISTS ${tmp}/never/summary.json OR EXISTS ${tmp}/never/camera_summary.json)
  message(SEND_ERROR "a refused run still wrote outputs")
endif()
