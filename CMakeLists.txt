cmake_minimum_required(VERSION 3.25)
project(mrvs VERSION 0.1.0 DESCRIPTION "Visual servoing with multirate sampling control" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)  # ViSP 3.5 (its config sets 17; its headers are not valid C++20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(MRVS_WERROR "Treat warnings in project code as errors" OFF)
option(MRVS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MRVS_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(MRVS_FUZZ "Build only the libraries and the libFuzzer targets of tests/fuzz (clang)" OFF)

# Each binary records only the shared libraries it uses: the controller's process then no longer loads
# OSMesa, LLVM and ViSP (about 80 ms of dynamic loading at every start, see docs/PERFORMANCE.md).
add_link_options(LINKER:--as-needed)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
# fmt builds messages and console text inside the sources only (linked PRIVATE); a static library still
# passes it on to what links it, so cmake/mrvsConfig.cmake.in finds it too.
find_package(fmt 9 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(VISP REQUIRED COMPONENTS visp_core visp_blob)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(X264 REQUIRED IMPORTED_TARGET x264)
if(MRVS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
find_package(Python3 COMPONENTS Interpreter)

include(GNUInstallDirs)
include(cmake/MrvsWarnings.cmake)
include(cmake/MrvsTargets.cmake)
include(cmake/LcmGen.cmake)

# Apps find their plotting scripts and sibling binaries through these.
set(MRVS_SOURCE_DIR ${PROJECT_SOURCE_DIR})

enable_testing()
add_subdirectory(lcmtypes)
add_subdirectory(src/mrvs)
if(MRVS_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(apps)
include(cmake/MrvsInstall.cmake)
add_subdirectory(tests)
if(MRVS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
