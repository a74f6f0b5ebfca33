#pragma once
// Helpers shared by the unit tests: the message of the error a call throws, a parameter struct's broken
// rule, a scratch folder of one test (removed at its end), a file's content, and an environment variable
// set for a scope.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "mrvs/common/error.h"
#include "mrvs/common/param_error.h"

namespace mrvs::test {

/// The message of the exception of type E that `fn` throws, or `none` when it throws nothing.
template <class E = UserError>
std::string ErrorOf(const std::function<void()>& fn, const std::string& none = "") {
  try {
    fn();
  } catch (const E& e) {
    return e.what();
  }
  return none;
}

/// The message of the RunError that `fn` throws, or "no error".
inline std::string RunErrorOf(const std::function<void()>& fn) { return ErrorOf<RunError>(fn, "no error"); }

/// "" when the parameter struct `p` is valid, otherwise its first broken rule (ParamError::Message());
/// IsValid(nullptr) must give the same verdict.
template <class Params>
std::string BrokenRule(const Params& p) {
  ParamError e;
  const bool valid = p.IsValid(&e);
  EXPECT_EQ(p.IsValid(nullptr), valid);
  return valid ? "" : e.Message();
}

/// The whole content of a file ("" when it cannot be read).
inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace internal {

// The folders that FreshDir made for the running test, removed as the test ends. The first FreshDir of
// the process hands it to gtest as a listener (which gtest then owns).
class FreshDirs : public ::testing::EmptyTestEventListener {
 public:
  static FreshDirs& Get() {
    static FreshDirs* const dirs = [] {
      auto* d = new FreshDirs;
      ::testing::UnitTest::GetInstance()->listeners().Append(d);
      return d;
    }();
    return *dirs;
  }
  void Add(const std::filesystem::path& dir) { dirs_.push_back(dir); }
  void OnTestEnd(const ::testing::TestInfo&) override {
    for (const auto& dir : dirs_) {
      std::error_code ignored;  // a folder the test removed itself, or one it made unremovable
      std::filesystem::remove_all(dir, ignored);
    }
    dirs_.clear();
  }

 private:
  std::vector<std::filesystem::path> dirs_;
};

}  // namespace internal

/// A fresh, empty folder under the system's temporary directory, named after this process and the
/// running test (mrvs_<pid>_<suite>_<test><tag>), so that two runs of a suite at once never share one;
/// removed when the test ends. A second call with the same tag in one test empties the folder again.
inline std::string FreshDir(const std::string& tag = "") {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mrvs_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name() + tag);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  internal::FreshDirs::Get().Add(dir);
  return dir.string();
}

/// A fixture with a folder of its own under the system's temporary directory
/// (mrvs_<prefix>_<pid>_<test name>), made before the test and removed after it.
class ScratchDirTest : public ::testing::Test {
 protected:
  explicit ScratchDirTest(std::string prefix = "test") : prefix_(std::move(prefix)) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("mrvs_" + prefix_ + "_" + std::to_string(::getpid()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  /// Writes `text` to dir/name (bytes as given) and returns the path.
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  const std::filesystem::path& dir() const { return dir_; }

  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

/// An environment variable set to `value` (nullptr: unset) for the life of this object, which then
/// gives it back its earlier value, or unsets it again if it was unset before.
class ScopedEnv {
 public:
  ScopedEnv(std::string name, const char* value) : name_(std::move(name)) {
    if (const char* was = std::getenv(name_.c_str())) before_ = was;
    Set(value);
  }
  ~ScopedEnv() { Set(before_ ? before_->c_str() : nullptr); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

  /// Sets the variable to `value` (nullptr: unsets it); the earlier value still comes back at the end.
  void Set(const char* value) const {
    if (value)
      ::setenv(name_.c_str(), value, 1);
    else
      ::unsetenv(name_.c_str());
  }
  void Unset() const { Set(nullptr); }

 private:
  std::string name_;
  std::optional<std::string> before_;
};

}  // namespace mrvs::test
