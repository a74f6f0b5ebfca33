add_executable(arm_bench arm_bench.cc)
target_link_libraries(arm_bench PRIVATE mrvs::arm benchmark::benchmark benchmark::benchmark_main mrvs_warnings)
set_target_properties(arm_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
