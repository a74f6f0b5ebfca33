# Module render: sources added as the module grows.
add_library(mrvs_render INTERFACE)
add_library(mrvs::render ALIAS mrvs_render)
target_include_directories(mrvs_render INTERFACE ${PROJECT_SOURCE_DIR}/src)
