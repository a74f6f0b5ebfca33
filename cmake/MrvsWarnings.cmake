# Warning flags for project code only (dependencies' headers are included as SYSTEM by their
# imported targets, so they do not trip -Werror).
add_library(mrvs_warnings INTERFACE)
target_compile_options(mrvs_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(MRVS_WERROR)
  target_compile_options(mrvs_warnings INTERFACE -Werror)
endif()
if(MRVS_SANITIZE)
  target_compile_options(mrvs_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                 -fno-sanitize-recover=undefined)
  target_link_options(mrvs_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(MRVS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MRVS_FUZZ needs clang (libFuzzer): use the fuzz preset")
  endif()
  # Coverage for libFuzzer in every project library; the targets link the fuzzer itself.
  target_compile_options(mrvs_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                                                 -fno-sanitize-recover=undefined)
  target_link_options(mrvs_warnings INTERFACE -fsanitize=address,undefined)
endif()
