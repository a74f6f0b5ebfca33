# End-to-end runs of the pipeline, each in a private network namespace (netns.sh) so that LCM's UDP
# multicast never leaves this machine's loopback.
add_executable(rogue_peer rogue_peer.cc)
target_link_libraries(rogue_peer PRIVATE mrvs::messaging mrvs_warnings)
set_target_properties(rogue_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)

set(E2E_WORK ${PROJECT_BINARY_DIR}/e2e)
function(mrvs_e2e name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "FIXTURES_SETUP;FIXTURES_REQUIRED" ${ARGN})
  add_test(NAME e2e.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns.sh /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/e2e.py ${name}
                   --bin ${PROJECT_BINARY_DIR}/bin --tools ${PROJECT_BINARY_DIR}/tests --work ${E2E_WORK}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(e2e.${name} PROPERTIES LABELS e2e TIMEOUT 600 RUN_SERIAL TRUE)
  if(ARG_FIXTURES_SETUP)
    set_tests_properties(e2e.${name} PROPERTIES FIXTURES_SETUP "${ARG_FIXTURES_SETUP}")
  endif()
  if(ARG_FIXTURES_REQUIRED)
    set_tests_properties(e2e.${name} PROPERTIES FIXTURES_REQUIRED "${ARG_FIXTURES_REQUIRED}")
  endif()
endfunction()

mrvs_e2e(fig9_feedforward FIXTURES_SETUP fig9)
mrvs_e2e(fig9_feedback FIXTURES_SETUP fig9)
mrvs_e2e(fig9_single_rate FIXTURES_SETUP fig9)
mrvs_e2e(fig9_compare FIXTURES_REQUIRED fig9)
mrvs_e2e(repeatable)
mrvs_e2e(camera_killed)
mrvs_e2e(rogue_peer)
mrvs_e2e(isolation)
mrvs_e2e(replay_other_run)
mrvs_e2e(two_hosts)
mrvs_e2e(external_camera)
mrvs_e2e(sigint)
mrvs_e2e(frame_drops)
mrvs_e2e(target_leaves_image)
mrvs_e2e(lcm_log)
mrvs_e2e(realtime)
