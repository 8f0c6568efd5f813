// writeFileAtomically's temporary files: which names are theirs, and removing the ones a
// killed writer left behind without touching anything else.

#include "humanfit/core/atomic_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_support/file_contents.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

using ::testing::ElementsAre;

TEST(AtomicWriteLeftovers, NamesEndingInTmpAndHexDigitsAreTemporaries) {
  EXPECT_TRUE(isAtomicWriteTemporary("registered.ply.tmp-3f9a0c"));
  EXPECT_TRUE(isAtomicWriteTemporary("summary.csv.tmp-0"));
  EXPECT_FALSE(isAtomicWriteTemporary("registered.ply"));
  EXPECT_FALSE(isAtomicWriteTemporary("notes.tmp-"));
  EXPECT_FALSE(isAtomicWriteTemporary("notes.tmp-draft"));
  EXPECT_FALSE(isAtomicWriteTemporary("a.tmp-3F9A"));  // the writer's digits are lower case
  EXPECT_FALSE(isAtomicWriteTemporary("a.tmp-12.ply"));
}

TEST(AtomicWriteLeftovers, RemovesOnlyTheTemporariesOfTheFolderItself) {
  testing::TemporaryDirectory folder("humanfit_leftovers");
  testing::writeFileBytes(folder.file("report.json"), "{}");
  testing::writeFileBytes(folder.file("report.json.tmp-1a2b"), "{\"sta");
  testing::writeFileBytes(folder.file("fitted.ply.tmp-ff"), "ply\n");
  std::filesystem::create_directories(folder.path() / "scan");
  testing::writeFileBytes(folder.file("scan/error.ply.tmp-01"), "ply\n");
  EXPECT_EQ(removeAtomicWriteLeftovers(folder.path().string()), 2);
  EXPECT_THAT(folder.fileNames(), ElementsAre("report.json", "scan"));
  EXPECT_TRUE(std::filesystem::exists(folder.file("scan/error.ply.tmp-01")));
  EXPECT_EQ(removeAtomicWriteLeftovers(folder.file("no-such-folder")), 0);
}

TEST(AtomicWriteLeftovers, AWriteThatFailsLeavesNoTemporary) {
  testing::TemporaryDirectory folder("humanfit_leftovers");
  EXPECT_THROW(writeFileAtomically(folder.file("a.txt"),
                                   [](std::ostream& out) {
                                     out << "half";
                                     throw std::runtime_error("interrupted");
                                   }),
               std::runtime_error);
  EXPECT_TRUE(folder.fileNames().empty());
}

}  // namespace
}  // namespace humanfit
