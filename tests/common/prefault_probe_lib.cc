// A library with 1 MiB of .bss that nothing writes: tests/common/prefault_test.cc counts how much of it is
// resident once the library is loaded, with and without the rtld-audit module.
#include <cstddef>

namespace {
alignas(4096) unsigned char area[1 << 20];
}  // namespace

extern "C" __attribute__((visibility("default"))) const unsigned char* mrvs_probe_area(size_t* size) {
  *size = sizeof area;
  return area;
}
