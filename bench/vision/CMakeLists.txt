# Camera speed: render, extract, render + extract, and ViSP's vpImageSimulator on the same scene.
# ViSP's vpImageSimulator is included by one file only, which links ViSP's robot module.
add_library(mrvs_bench_visp_simulator OBJECT visp_simulator_scene.cc)
target_include_directories(mrvs_bench_visp_simulator PRIVATE $<TARGET_PROPERTY:mrvs_vision,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(mrvs_bench_visp_simulator PRIVATE mrvs_warnings opencv_core visp_core visp_robot)

add_executable(vision_bench vision_bench.cc $<TARGET_OBJECTS:mrvs_bench_visp_simulator>)
target_link_libraries(vision_bench PRIVATE mrvs::render mrvs::vision opencv_imgproc visp_core visp_robot
                                           benchmark::benchmark fmt::fmt mrvs_warnings)
set_target_properties(vision_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(vision_noise_survey noise_survey.cc)
target_link_libraries(vision_noise_survey PRIVATE mrvs::render mrvs::vision fmt::fmt mrvs_warnings)
set_target_properties(vision_noise_survey PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
