# Module messaging: sources added as the module grows.
add_library(mrvs_messaging INTERFACE)
add_library(mrvs::messaging ALIAS mrvs_messaging)
target_include_directories(mrvs_messaging INTERFACE ${PROJECT_SOURCE_DIR}/src)
