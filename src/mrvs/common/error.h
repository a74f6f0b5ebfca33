#pragma once
// The three kinds of failure:
//  - programming errors: assert();
//  - broken invariants at run time: MRVS_CHECK, always on, aborts with a message;
//  - bad user input (scenario, flags, messages): throw UserError, which the app turns into one line on
//    stderr and exit code 2. A failure while running that is not the user's input: RunError, exit code 1.
#include <stdexcept>
#include <string>

namespace mrvs {

/// Bad input from the user: a scenario file, a flag, a value. Exit code 2.
class UserError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A failure while running (a dead peer, an unwritable file, a lost target). Exit code 1.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] void CheckFailed(const char* expr, const char* file, int line, const std::string& message);

}  // namespace mrvs

/// Always-on invariant check: prints the condition and message, then aborts.
#define MRVS_CHECK(cond, message)                                           \
  do {                                                                      \
    if (!(cond)) ::mrvs::CheckFailed(#cond, __FILE__, __LINE__, (message)); \
  } while (0)
