// prefault_probe LIBRARY: loads LIBRARY (tests/common/prefault_probe_lib.cc) and prints how many of the
// pages of its untouched .bss area are resident, and of how many: "RESIDENT PAGES".
#include <dlfcn.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: prefault_probe LIBRARY\n");
    return 2;
  }
  void* lib = ::dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
  if (lib == nullptr) {
    std::fprintf(stderr, "prefault_probe: %s\n", ::dlerror());
    return 2;
  }
  using Area = const unsigned char* (*)(size_t*);
  const auto area = reinterpret_cast<Area>(::dlsym(lib, "mrvs_probe_area"));
  if (area == nullptr) {
    std::fprintf(stderr, "prefault_probe: no mrvs_probe_area in %s\n", argv[1]);
    return 2;
  }
  size_t size = 0;
  const unsigned char* p = area(&size);
  const size_t page = static_cast<size_t>(::sysconf(_SC_PAGESIZE));
  std::vector<unsigned char> resident(size / page);
  if (::mincore(const_cast<unsigned char*>(p), size, resident.data()) != 0) {
    std::perror("prefault_probe: mincore");
    return 2;
  }
  size_t n = 0;
  for (unsigned char r : resident) n += r & 1;
  std::printf("%zu %zu\n", n, resident.size());
  return 0;
}
