// The batch's index.html on hand-made output folders: the page is well-formed (every
// element closed in order, attributes quoted, no bare '&' or '<'), lists every scan once,
// worst first, and every link and thumbnail resolves to a file; pending scans make the page
// reload itself; rows read their check and distances from report.json.
#include "humanfit/registration/batch_index.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "test_support/file_contents.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Empty when `page` is well-formed XML-compatible HTML, else the first problem: each tag
// closes the innermost open one, void elements are self-closed, attribute values are
// quoted, and '&' starts one of the five XML entities or a numeric one.
std::string wellFormedProblem(const std::string& page) {
  std::vector<std::string> open;
  std::size_t at = 0;
  if (page.rfind("<!DOCTYPE html>", 0) == 0) at = std::string("<!DOCTYPE html>").size();
  const std::regex entity("&(amp|lt|gt|quot|apos|#[0-9]+);");
  while (at < page.size()) {
    if (page[at] == '&') {
      std::smatch match;
      const std::string rest = page.substr(at, 8);
      if (!std::regex_search(rest, match, entity) || match.position(0) != 0)
        return "a bare '&' at " + std::to_string(at);
      at += match.length(0);
      continue;
    }
    if (page[at] == '>') return "a bare '>' at " + std::to_string(at);
    if (page[at] != '<') {
      ++at;
      continue;
    }
    const std::size_t end = page.find('>', at);
    if (end == std::string::npos) return "an unclosed tag at " + std::to_string(at);
    std::string tag = page.substr(at + 1, end - at - 1);
    at = end + 1;
    if (!tag.empty() && tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) return "</" + tag.substr(1) + "> closes nothing open";
      open.pop_back();
      continue;
    }
    const bool self_closed = !tag.empty() && tag.back() == '/';
    if (self_closed) tag.pop_back();
    const std::size_t name_end = tag.find_first_of(" \t\n");
    const std::string name = tag.substr(0, name_end);
    const std::string attributes = name_end == std::string::npos ? "" : tag.substr(name_end);
    if (!std::regex_match(attributes, std::regex("(\\s+[a-z-]+=\"[^\"<]*\")*\\s*"))) {
      return "unquoted or malformed attributes in <" + tag + ">";
    }
    if ((name == "meta" || name == "img" || name == "br") != self_closed) return "<" + name + "> self-closed wrongly";
    if (!self_closed) open.push_back(name);
  }
  if (!open.empty()) return "<" + open.back() + "> is never closed";
  return "";
}

// Every href and src value, percent-decoded.
std::vector<std::string> links(const std::string& page) {
  std::vector<std::string> found;
  const std::regex link("(href|src)=\"([^\"]*)\"");
  for (auto match = std::sregex_iterator(page.begin(), page.end(), link); match != std::sregex_iterator(); ++match) {
    std::string value = (*match)[2], decoded;
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (value[i] == '%' && i + 2 < value.size()) {
        decoded += static_cast<char>(std::stoi(value.substr(i + 1, 2), nullptr, 16));
        i += 2;
      } else {
        decoded += value[i];
      }
    }
    found.push_back(decoded);
  }
  return found;
}

class BatchIndexTest : public ::testing::Test {
 protected:
  // A folder OUTDIR/<name> with preview.png and a report.json of that status and p95 (scan
  // units, times `scale` to metres).
  BatchItemResult finished(int index, const std::string& name, const std::string& check, double p95, double scale = 1.0,
                           bool resumed = false) {
    BatchItemResult result;
    result.item = item(index, name);
    result.status = BatchStatus::Registered;
    result.resumed = resumed;
    fs::create_directories(result.item.output_dir);
    std::ofstream(result.item.output_dir + "/preview.png") << "png";
    std::ofstream(result.item.output_dir + "/report.json")
        << R"({"status": ")" << check << R"(", "scale": )" << scale
        << R"(, "self_check": {"reasons": ["a reason"]}, "errors": {"scan_to_registered": {"mean": )" << p95 / 2
        << R"(, "p95": )" << p95 << "}}}";
    return result;
  }
  BatchItem item(int index, const std::string& name) {
    BatchItem item;
    item.index = index;
    item.line = index + 1;
    item.scan_path = "scans/" + name + ".ply";
    item.output_dir = (folder_.path() / name).string();
    return item;
  }
  std::string indexPath() const { return folder_.file("index.html"); }

  testing::TemporaryDirectory folder_{"humanfit_batch_index"};
};

TEST_F(BatchIndexTest, ListsEveryScanOnceWorstFirstAndEveryLinkResolves) {
  BatchItemResult job_failed;
  job_failed.item = item(3, "broken");
  job_failed.status = BatchStatus::Failed;
  job_failed.message = "the 'vertex' element has no 'y' property & more";
  std::vector<BatchIndexRow> rows = {
      finishedIndexRow(finished(0, "good", "ok", 0.002)),
      finishedIndexRow(finished(1, "odd name & <more>", "suspect", 0.004)),
      finishedIndexRow(finished(2, "bad", "failed", 0.03)),
      finishedIndexRow(job_failed),
      finishedIndexRow(finished(4, "millimetres", "ok", 6.0, 0.001, true)),  // 6 mm: worse than "good"
      pendingIndexRow(item(5, "later")),
  };
  EXPECT_EQ(rows[4].p95_mm, 6.0);
  EXPECT_EQ(rows[1].check, "suspect");
  EXPECT_EQ(rows[1].reasons, "a reason");
  EXPECT_FALSE(rows[3].has_report);  // a failed job links to nothing
  writeBatchIndexHtml(indexPath(), rows, "batch <1>");
  const std::string page = testing::readFileBytes(indexPath());

  EXPECT_EQ(wellFormedProblem(page), "") << page;
  EXPECT_THAT(page, HasSubstr("<title>batch &lt;1&gt;</title>"));
  EXPECT_THAT(page, HasSubstr("odd name &amp; &lt;more&gt;"));
  EXPECT_THAT(page, HasSubstr("job failed: the &#39;vertex&#39; element has no &#39;y&#39; property &amp; more"));
  EXPECT_THAT(page, HasSubstr("http-equiv=\"refresh\""));                   // a scan is pending
  EXPECT_THAT(page, HasSubstr("ok: a reason (complete before this run)"));  // the resumed one
  // Each scan once, in the order: job failed, check failed, suspect, ok by p95, pending.
  std::vector<std::string> order;
  const std::regex scan_cell("<td>scans/([^<]*)\\.ply</td>");
  for (auto match = std::sregex_iterator(page.begin(), page.end(), scan_cell); match != std::sregex_iterator();
       ++match) {
    order.push_back((*match)[1]);
  }
  EXPECT_EQ(order,
            (std::vector<std::string>{"broken", "bad", "odd name &amp; &lt;more&gt;", "millimetres", "good", "later"}));
  // Every link and thumbnail resolves: the four finished folders' preview (link and image)
  // and report.
  const std::vector<std::string> targets = links(page);
  EXPECT_EQ(targets.size(), 4u * 4u);
  for (const std::string& target : targets) {
    EXPECT_FALSE(fs::path(target).is_absolute()) << target;
    EXPECT_TRUE(fs::exists(folder_.path() / target)) << target;
  }
  EXPECT_THAT(targets, ::testing::Contains("odd name & <more>/report.json"));

  // Once nothing is pending the page no longer reloads itself.
  rows.pop_back();
  writeBatchIndexHtml(indexPath(), rows, "batch");
  EXPECT_THAT(testing::readFileBytes(indexPath()), ::testing::Not(HasSubstr("refresh")));
}

TEST_F(BatchIndexTest, AFolderWithoutAReadableReportHasNoCheckAndNoDistances) {
  BatchItemResult result = finished(0, "a", "ok", 0.002);
  std::ofstream(result.item.output_dir + "/report.json") << "{ not json";
  const BatchIndexRow row = finishedIndexRow(result);
  EXPECT_EQ(row.check, "");
  EXPECT_LT(row.p95_mm, 0.0);
  EXPECT_TRUE(row.has_preview);
  writeBatchIndexHtml(indexPath(), {row}, "batch");
  EXPECT_THAT(testing::readFileBytes(indexPath()), HasSubstr("no self-check in report.json"));
}

TEST(BatchIndexPath, IsIndexHtmlOrOnePerShard) {
  EXPECT_EQ(batchIndexPath("out"), (fs::path("out") / "index.html").string());
  EXPECT_EQ(batchIndexPath("out", Shard{1, 4}), (fs::path("out") / "index-1-of-4.html").string());
}

}  // namespace
}  // namespace humanfit
