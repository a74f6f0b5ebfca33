// Fuzz target: a scenario file as a user could write it. Whatever the bytes, LoadScenario either loads
// a scenario or refuses it with a UserError; any other exception, a crash, a sanitizer report, a hang or
// unbounded memory is a bug. Seeded with config/*.yaml.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "mrvs/common/error.h"
#include "mrvs/scenario/loader.h"

namespace {

// The file LoadScenario reads: one of this process's own in the temporary directory, rewritten for each
// input and removed when the process exits.
struct InputFile {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("mrvs_loader_fuzz_" + std::to_string(getpid()) + ".yaml")).string();
  ~InputFile() { std::remove(path.c_str()); }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const InputFile input;
  const std::string& path = input.path;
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
