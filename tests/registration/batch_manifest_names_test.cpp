// Output names of a large manifest whose scans share one file name in different folders
// (subject folders each holding scan.ply, a common layout) take time linear in the scans:
// trying the suffixes _2 .. _i for scan i would take minutes for these 20,000.
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "humanfit/registration/batch.h"
#include "test_support/file_contents.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

TEST(BatchManifestNames, TwentyThousandScansOfOneFileNameAreNamedInLinearTime) {
  testing::TemporaryDirectory folder;
  constexpr int kScans = 20000;
  std::string manifest;
  for (int scan = 0; scan < kScans; ++scan) manifest += "subject" + std::to_string(scan) + "/scan.ply\n";
  const std::string path = folder.file("scans.txt");
  testing::writeFileBytes(path, manifest);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<BatchItem> items = readManifest(path, "out");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(items.size(), static_cast<std::size_t>(kScans));
  EXPECT_EQ(items[0].output_dir, "out/scan");
  EXPECT_EQ(items[1].output_dir, "out/scan_2");
  EXPECT_EQ(items[kScans - 1].output_dir, "out/scan_" + std::to_string(kScans));
  EXPECT_LT(seconds, 10.0);
}

}  // namespace
}  // namespace humanfit
