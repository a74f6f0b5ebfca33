# The renderer against OSMesa's own floor, at both shipped image sizes (bench/render/render_floor.cc).
add_executable(render_floor render_floor.cc)
target_link_libraries(render_floor PRIVATE mrvs::render mrvs::vision fmt::fmt mrvs_warnings)
set_target_properties(render_floor PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
