# Module io: sources added as the module grows.
add_library(mrvs_io INTERFACE)
add_library(mrvs::io ALIAS mrvs_io)
target_include_directories(mrvs_io INTERFACE ${PROJECT_SOURCE_DIR}/src)
