# Modules in dependency order (docs/ARCHITECTURE.md).
add_subdirectory(common)
add_subdirectory(control)
add_subdirectory(arm)
add_subdirectory(vision)
add_subdirectory(render)
add_subdirectory(scenario)
add_subdirectory(io)
add_subdirectory(messaging)
