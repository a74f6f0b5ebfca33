# The pipeline benchmark: each stage alone (mrvs_bench_stages), compared by bench/pipeline.sh with the
# whole pipeline (mrvs_run).
add_executable(mrvs_bench_stages stages.cc)
target_link_libraries(mrvs_bench_stages PRIVATE mrvs_app_common mrvs::pipeline mrvs::summary fmt::fmt mrvs_warnings)
set_target_properties(mrvs_bench_stages PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
