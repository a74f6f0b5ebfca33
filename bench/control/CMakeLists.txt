# Speed of the multirate control library: Controller::Step() of each design, the Fig. 8 response and
# the Fig. 10 sweep, exact. Run with --benchmark_repetitions=10 for medians.
add_executable(control_bench control_bench.cc)
target_link_libraries(control_bench PRIVATE mrvs::control benchmark::benchmark benchmark::benchmark_main mrvs_warnings)
set_target_properties(control_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
