// Folder locks: exclusive between holders, released when the holder is destroyed or its
// process is killed, and naming the holder's process.

#include "humanfit/registration/batch_lock.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <optional>

#include "humanfit/core/error.h"
#include "test_support/error_message.h"
#include "test_support/file_contents.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

TEST(FolderLock, IsExclusiveUntilReleasedAndCreatesTheFolder) {
  testing::TemporaryDirectory root("humanfit_lock");
  const std::string folder = root.file("out/scan");
  std::optional<FolderLock> held = FolderLock::tryAcquire(folder);
  ASSERT_TRUE(held.has_value());
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(folder) / kFolderLockFile));
  EXPECT_FALSE(FolderLock::tryAcquire(folder).has_value());
  EXPECT_EQ(folderLockHolder(folder), "process " + std::to_string(::getpid()));
  held.reset();
  EXPECT_TRUE(FolderLock::tryAcquire(folder).has_value());
  EXPECT_EQ(folderLockHolder(root.file("elsewhere")), "another process");
}

TEST(FolderLock, AKilledHolderReleasesIt) {
  testing::TemporaryDirectory root("humanfit_lock");
  const std::string folder = root.file("scan");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const FolderLock lock = FolderLock::acquire(folder);
    const char byte = 'x';
    if (::write(ready[1], &byte, 1) != 1) ::_exit(1);
    ::pause();
    ::_exit(0);
  }
  char byte = 0;
  ASSERT_EQ(::read(ready[0], &byte, 1), 1);
  EXPECT_FALSE(FolderLock::tryAcquire(folder).has_value());
  EXPECT_EQ(folderLockHolder(folder), "process " + std::to_string(child));
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_TRUE(FolderLock::tryAcquire(folder).has_value());
  ::close(ready[0]);
  ::close(ready[1]);
}

TEST(FolderLock, AFolderThatCannotBeCreatedIsAnErrorNamingIt) {
  testing::TemporaryDirectory root("humanfit_lock");
  testing::writeFileBytes(root.file("file"), "not a folder");
  EXPECT_THAT(testing::errorMessage([&] { FolderLock::acquire(root.file("file/scan")); }),
              ::testing::HasSubstr("cannot create the folder '" + root.file("file/scan") + "'"));
  EXPECT_THAT(testing::errorMessage([&] { FolderLock::tryAcquire(root.file("file/scan")); }),
              ::testing::HasSubstr("cannot create the folder '" + root.file("file/scan") + "'"));
}

}  // namespace
}  // namespace humanfit
