# A standalone project that uses an installed mrvs (cmake --install): designs a multirate feedback
# repetitive controller and runs it against the plant of eq. (26) beside the single-rate one.
#   cmake -S examples -B build/example -DCMAKE_PREFIX_PATH=<mrvs prefix> && cmake --build build/example
cmake_minimum_required(VERSION 3.25)
project(mrvs_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(mrvs 0.1 REQUIRED)
add_executable(feedback_repetitive feedback_repetitive.cc)
target_link_libraries(feedback_repetitive PRIVATE mrvs::control)
