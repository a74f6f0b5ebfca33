// FolderLock: one holder of a folder at a time, named in the refusal; the processes it starts hold the
// folder with it; the kernel lets go when the last of them ends, however it ends.
#include "mrvs/common/folder_lock.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <string>

#include "mrvs/common/error.h"
#include "mrvs/test/test_util.h"

namespace mrvs {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

class FolderLockTest : public test::ScratchDirTest {
 protected:
  FolderLockTest() : test::ScratchDirTest("folder_lock") {}
  std::string Dir() const { return dir().string(); }
};

TEST_F(FolderLockTest, ASecondHolderIsRefusedWithOneLineNamingTheFirst) {
  const FolderLock first = FolderLock::Take(Dir());
  const std::string why = test::ErrorOf<UserError>([&] { FolderLock::Take(Dir()); });
  EXPECT_THAT(why, StartsWith(Dir() + " is in use by "));
  EXPECT_THAT(why, HasSubstr("(pid " + std::to_string(::getpid()) + ")"));
  EXPECT_THAT(why, HasSubstr("common_test")) << "the holder's program by name";
  EXPECT_THAT(why, HasSubstr("give another --out"));
  EXPECT_EQ(why.find('\n'), std::string::npos);
}

TEST_F(FolderLockTest, TheFolderIsFreeOnceItsHolderLetsGo) {
  std::optional<FolderLock> first(FolderLock::Take(Dir()));
  first.reset();
  EXPECT_NO_THROW(FolderLock::Take(Dir()));
  // Another folder is another lock.
  std::filesystem::create_directories(dir() / "other");
  const FolderLock a = FolderLock::Take(Dir());
  EXPECT_NO_THROW(FolderLock::Take((dir() / "other").string()));
}

// A child started while the folder is held holds it too, after the parent has let go, until it ends: a
// run's processes keep their folder in use even when their launcher is gone.
TEST_F(FolderLockTest, AChildHoldsTheFolderUntilItEnds) {
  std::optional<FolderLock> held(FolderLock::Take(Dir()));
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::pause();  // until killed
    ::_exit(0);
  }
  held.reset();  // this process's descriptor closed; the child's copy remains
  EXPECT_THAT(test::ErrorOf<UserError>([&] { FolderLock::Take(Dir()); }), HasSubstr(" is in use by "));
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_NO_THROW(FolderLock::Take(Dir())) << "SIGKILL of the last holder frees the folder";
}

TEST_F(FolderLockTest, AFolderThatIsNotThereIsARunError) {
  EXPECT_THAT(test::RunErrorOf([&] { FolderLock::Take(Dir() + "/missing"); }),
              StartsWith("cannot open the folder " + Dir() + "/missing: "));
}

}  // namespace
}  // namespace mrvs
