# Module vision: sources added as the module grows.
add_library(mrvs_vision INTERFACE)
add_library(mrvs::vision ALIAS mrvs_vision)
target_include_directories(mrvs_vision INTERFACE ${PROJECT_SOURCE_DIR}/src)
