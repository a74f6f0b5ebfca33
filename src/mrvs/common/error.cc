#include "mrvs/common/error.h"

#include <cstdio>
#include <cstdlib>

namespace mrvs {

void CheckFailed(const char* expr, const char* file, int line, const std::string& message) {
  // std::fprintf: fmt::print throws when stderr cannot be written, and a failed check must reach the abort.
  std::fprintf(stderr, "mrvs: internal error: %s (%s) at %s:%d\n", message.c_str(), expr, file, line);
  std::fflush(stderr);
  std::abort();
}

}  // namespace mrvs
