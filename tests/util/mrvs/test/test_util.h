#pragma once
// Helpers shared by the unit tests: the message of the error a call throws, a parameter struct's broken
// rule, a scratch folder of one test
// (removed at its end), a file's content, and the loader's message for the default scenario with overrides.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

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

}  // namespace mrvs::test
