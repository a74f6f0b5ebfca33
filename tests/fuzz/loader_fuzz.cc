// Fuzz target: a scenario file as a user could write it. Whatever the bytes, LoadScenario either loads
// a scenario or refuses it with a UserError; any other exception, a crash, a sanitizer report, a hang or
// unbounded memory is a bug. Seeded with config/*.yaml.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "mrvs/common/error.h"
#include "mrvs/scenario/loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/mrvs_loader_fuzz_" + std::to_string(getpid()) + ".yaml";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    mrvs::scenario::LoadScenario(path);
  } catch (const mrvs::UserError&) {
  }
  return 0;
}
