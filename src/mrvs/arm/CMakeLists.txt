# Module arm: sources added as the module grows.
add_library(mrvs_arm INTERFACE)
add_library(mrvs::arm ALIAS mrvs_arm)
target_include_directories(mrvs_arm INTERFACE ${PROJECT_SOURCE_DIR}/src)
