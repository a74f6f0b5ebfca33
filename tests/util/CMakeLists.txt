# What many tests share, header-only, in mrvs/test/: test_util.h (the message of a thrown error, a scratch
# folder per test, a file's content, an environment variable set for a scope), failure_util.h (real write
# failures: a child process, a file size limit, a small or read-only mount, a full disk), scenario_util.h
# (a scenario's loader message), svg_util.h and private_network.h.
add_library(mrvs_test_util INTERFACE)
target_include_directories(mrvs_test_util INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrvs_test_util INTERFACE GTest::gtest mrvs::common)

# The allocation counter (mrvs/test/alloc_counter.h): it replaces malloc for the whole test binary.
add_library(mrvs_test_alloc STATIC alloc_counter.cc)
target_include_directories(mrvs_test_alloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mrvs_test_alloc PRIVATE mrvs_warnings)
