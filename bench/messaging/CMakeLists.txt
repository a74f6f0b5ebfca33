# A message there and back between two processes through messaging::Bus, with each receiving path
# (bench/messaging/bus_roundtrip.cc).
add_executable(bus_roundtrip bus_roundtrip.cc)
target_link_libraries(bus_roundtrip PRIVATE mrvs::messaging fmt::fmt mrvs_warnings)
set_target_properties(bus_roundtrip PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
