// registrationOutputsComplete and registrationRecord on hand-made output folders: a
// complete folder, one a rerun interrupted before its report.json, a missing file, and
// reports whose status is not a finished registration's.
#include "humanfit/registration/registration_outputs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_support/error_message.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

// Writes every output file of registrationOutputFiles() into `folder` (placeholder
// contents; the function under test looks at report.json only), report.json as given.
void writeOutputs(const testing::TemporaryDirectory& folder, const std::string& report) {
  for (const std::string& name : registrationOutputFiles()) {
    std::ofstream(folder.file(name)) << (name == "report.json" ? report : "placeholder\n");
  }
}

TEST(RegistrationOutputs, TheFileListEndsWithTheReport) {
  const std::vector<std::string>& names = registrationOutputFiles();
  EXPECT_THAT(names, ::testing::UnorderedElementsAre("registered.ply", "fitted.ply", "params.json",
                                                     "correspondences.txt", "error.ply", "report.json"));
  EXPECT_EQ(names.back(), "report.json");
}

TEST(RegistrationOutputs, CompleteOnlyWithAFinishedStatusAndEveryFile) {
  testing::TemporaryDirectory folder("humanfit_outputs");
  for (const char* status : {"ok", "suspect", "failed"}) {
    writeOutputs(folder, std::string(R"({"status": ")") + status + R"(", "self_check": {"reasons": []}})");
    EXPECT_TRUE(registrationOutputsComplete(folder.file(""))) << status;
  }
  // Statuses of no finished registration, a report without one, and broken reports.
  for (const char* report : {R"({"status": "running"})", R"({"status": "OK"})", R"({"self_check": {}})", "[1, 2]",
                             R"({"status": "ok")", "", R"({"status": 1})", R"({"status": null})"}) {
    writeOutputs(folder, report);
    EXPECT_FALSE(registrationOutputsComplete(folder.file(""))) << report;
  }
  // An interrupted rerun: every file but report.json (removed before the others are written).
  writeOutputs(folder, R"({"status": "ok"})");
  std::filesystem::remove(folder.file("report.json"));
  EXPECT_FALSE(registrationOutputsComplete(folder.file("")));
  // A finished report whose mesh is gone.
  writeOutputs(folder, R"({"status": "ok"})");
  std::filesystem::remove(folder.file("registered.ply"));
  EXPECT_FALSE(registrationOutputsComplete(folder.file("")));
  EXPECT_FALSE(registrationOutputsComplete(folder.file("no-such-folder")));
}

TEST(RegistrationOutputs, TheRecordIsReadBackFromTheReport) {
  testing::TemporaryDirectory folder("humanfit_outputs");
  writeOutputs(folder, R"({"status": "suspect", "self_check": {"reasons": ["arm penetrates torso", "far from scan"]},
                           "seconds": 12.5, "partial": {"partial": false},
                           "errors": {"scan_to_registered": {"mean": 0.0021, "p95": 0.0063}, "set_aside_points": 4}})");
  const BatchRecord record = registrationRecord(folder.file(""));
  EXPECT_EQ(record.seconds, 12.5);
  EXPECT_EQ(record.fields, (BatchFields{{"check", "suspect"},
                                        {"check_reasons", "arm penetrates torso; far from scan"},
                                        {"mean_distance", "0.0021"},
                                        {"p95_distance", "0.0063"},
                                        {"set_aside_points", "4"},
                                        {"partial", "no"}}));
  writeOutputs(folder, R"({"status": "ok", "self_check": {"reasons": []}})");
  EXPECT_EQ(registrationRecord(folder.file("")).seconds, 0.0);
  EXPECT_EQ(registrationRecord(folder.file("")).fields, (BatchFields{{"check", "ok"}, {"check_reasons", ""}}));
  writeOutputs(folder, "[]");
  EXPECT_THAT(testing::errorMessage([&] { registrationRecord(folder.file("")); }),
              ::testing::HasSubstr("is not a JSON object"));
  EXPECT_THAT(testing::errorMessage([&] { registrationRecord(folder.file("no-such-folder")); }),
              ::testing::HasSubstr("cannot read"));
}

}  // namespace
}  // namespace humanfit
