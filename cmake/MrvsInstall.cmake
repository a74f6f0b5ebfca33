# cmake --install: the apps, the libraries with their headers (and the generated LCM type headers), the plot
# scripts and the scenarios under share/mrvs/, and a CMake package: find_package(mrvs) gives mrvs::control,
# mrvs::arm, mrvs::vision, mrvs::render, mrvs::scenario, mrvs::io, mrvs::summary, mrvs::messaging,
# mrvs::pipeline, mrvs::experiment, mrvs::common and mrvs::lcmtypes (examples/ builds against it).
include(CMakePackageConfigHelpers)

install(TARGETS mrvs_run mrvs_camera mrvs_controller mrvs_analyze mrvs_sweep mrvs_compare
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

get_property(MRVS_MODULES GLOBAL PROPERTY MRVS_MODULES)
# mrvs_warnings is linked privately by every module; a static library's private links are part of its
# interface, so the (flag-only) target goes into the package too.
install(TARGETS ${MRVS_MODULES} mrvs_warnings EXPORT mrvsTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/mrvs DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
install(EXPORT mrvsTargets NAMESPACE mrvs:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mrvs)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/mrvsConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/mrvsConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mrvs)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mrvsConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mrvsConfig.cmake ${PROJECT_BINARY_DIR}/mrvsConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mrvs)

# The apps find these relative to themselves (io/plot.h: <bin>/../share/mrvs/plot).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scripts/plot/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mrvs/plot
        FILES_MATCHING PATTERN "*.py" PATTERN "*.json")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mrvs/config)
