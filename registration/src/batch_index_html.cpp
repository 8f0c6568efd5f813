// The batch's contact sheet (batch_index.h).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <tuple>

#include "humanfit/core/atomic_file.h"
#include "humanfit/core/error.h"
#include "humanfit/registration/batch_index.h"

namespace humanfit {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kPreview = "preview.png";
constexpr const char* kReport = "report.json";
constexpr int kThumbnailWidth = 320;
constexpr int kRefreshSeconds = 30;

// Rank in the page: smaller is worse and comes first.
int severity(const BatchIndexRow& row) {
  if (row.batch_status == "failed") return 0;
  if (row.batch_status == "pending") return 5;
  if (row.check == "failed") return 1;
  if (row.check == "suspect") return 3;
  if (row.check == "ok") return 4;
  return 2;  // finished, but its report says nothing we know
}

bool worseFirst(const BatchIndexRow& a, const BatchIndexRow& b) {
  return std::make_tuple(severity(a), -a.p95_mm, a.item.index) < std::make_tuple(severity(b), -b.p95_mm, b.item.index);
}

// Text and attribute values: the five characters XML reserves, as entities.
std::string escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A relative path as a URL path: every byte but letters, digits, "-._~" and "/" as %XX (RFC 3986).
std::string urlPath(const fs::path& path) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : path.generic_string()) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

// The link from the index's folder to `file` in the item's folder.
std::string linkTo(const fs::path& index_folder, const std::string& output_dir, const char* file) {
  const fs::path target = fs::absolute(fs::path(output_dir) / file).lexically_normal();
  const fs::path relative = target.lexically_relative(fs::absolute(index_folder).lexically_normal());
  return urlPath(relative.empty() ? target : relative);
}

// object[key], or null when `object` is not an object or lacks the key.
json member(const json& object, const char* key) {
  if (!object.is_object()) return json();
  const auto found = object.find(key);
  return found == object.end() ? json() : *found;
}

std::string millimetres(double value) {
  if (value < 0) return "";
  char text[32];
  std::snprintf(text, sizeof text, "%.1f mm", value);
  return text;
}

std::string statusText(const BatchIndexRow& row) {
  if (row.batch_status == "failed") return "job failed: " + row.message;
  if (row.batch_status == "pending") return "pending";
  std::string text = row.check.empty() ? "no self-check in report.json" : row.check;
  if (!row.reasons.empty()) text += ": " + row.reasons;
  if (row.resumed) text += " (complete before this run)";
  return text;
}

void writeRow(std::ostream& out, const BatchIndexRow& row, int position, const fs::path& index_folder) {
  const std::string name = fs::path(row.item.output_dir).filename().string();
  out << "<tr class=\""
      << escaped(severity(row) == 0  ? "job-failed"
                 : row.check.empty() ? row.batch_status
                                     : row.check)
      << "\">\n<td>" << position << "</td>\n<td>";
  if (row.has_preview) {
    const std::string preview = escaped(linkTo(index_folder, row.item.output_dir, kPreview));
    out << "<a href=\"" << preview << "\"><img src=\"" << preview << "\" width=\"" << kThumbnailWidth
        << "\" loading=\"lazy\" alt=\"" << escaped("preview of " + name) << "\"/></a>";
  }
  out << "</td>\n<td>" << escaped(row.item.scan_path) << "</td>\n<td>" << escaped(statusText(row))
      << "</td>\n<td class=\"number\">" << millimetres(row.mean_mm) << "</td>\n<td class=\"number\">"
      << millimetres(row.p95_mm) << "</td>\n<td>";
  const auto link = [&](const char* file, const char* text) {
    out << "<a href=\"" << escaped(linkTo(index_folder, row.item.output_dir, file)) << "\">" << text << "</a>";
  };
  if (row.has_preview) link(kPreview, "preview");
  if (row.has_preview && row.has_report) out << " ";
  if (row.has_report) link(kReport, "report");
  out << "</td>\n</tr>\n";
}

}  // namespace

BatchIndexRow pendingIndexRow(const BatchItem& item) {
  BatchIndexRow row;
  row.item = item;
  row.batch_status = "pending";
  return row;
}

BatchIndexRow finishedIndexRow(const BatchItemResult& result) {
  BatchIndexRow row;
  row.item = result.item;
  row.batch_status = batchStatusName(result.status);
  row.message = result.message;
  row.resumed = result.resumed;
  if (result.status == BatchStatus::Failed) return row;  // whatever the folder holds is not this run's
  const fs::path folder(result.item.output_dir);
  std::error_code error;
  row.has_preview = fs::exists(folder / kPreview, error);
  row.has_report = fs::exists(folder / kReport, error);
  std::ifstream file(folder / kReport);
  if (!file) return row;
  const json report = json::parse(file, nullptr, false);
  if (report.is_discarded() || !report.is_object()) return row;
  const json status = member(report, "status");
  if (status.is_string()) row.check = status.get<std::string>();
  const json reasons = member(member(report, "self_check"), "reasons");
  if (reasons.is_array()) {
    for (const json& reason : reasons) {
      if (reason.is_string()) row.reasons += (row.reasons.empty() ? "" : "; ") + reason.get<std::string>();
    }
  }
  const json scale = member(report, "scale");
  const json errors = member(member(report, "errors"), "scan_to_registered");
  const json mean = member(errors, "mean"), p95 = member(errors, "p95");
  if (scale.is_number() && mean.is_number()) row.mean_mm = 1000.0 * scale.get<double>() * mean.get<double>();
  if (scale.is_number() && p95.is_number()) row.p95_mm = 1000.0 * scale.get<double>() * p95.get<double>();
  return row;
}

std::string batchIndexPath(const std::string& output_root, const Shard& shard) {
  const std::string name =
      shard.count == 1 ? "index.html"
                       : "index-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".html";
  return (fs::path(output_root) / name).string();
}

void writeBatchIndexHtml(const std::string& path, std::vector<BatchIndexRow> rows, const std::string& title) {
  std::stable_sort(rows.begin(), rows.end(), worseFirst);
  int counts[6] = {0, 0, 0, 0, 0, 0};
  for (const BatchIndexRow& row : rows) ++counts[severity(row)];
  const fs::path index_folder = fs::path(path).parent_path();
  if (!index_folder.empty()) {
    std::error_code error;
    fs::create_directories(index_folder, error);
    if (error) {
      throw Error("cannot create the folder '" + index_folder.string() + "' for '" + path + "': " + error.message());
    }
  }
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n";
    if (counts[5] > 0) out << "<meta http-equiv=\"refresh\" content=\"" << kRefreshSeconds << "\"/>\n";
    out << "<title>" << escaped(title) << "</title>\n"
        << "<style>\nbody { font-family: sans-serif; margin: 1em; }\ntable { border-collapse: collapse; }\n"
           "td, th { border-bottom: 1px solid #ccc; padding: 4px 8px; text-align: left; vertical-align: middle; }\n"
           "tr.job-failed td, tr.failed td { background: #fdd; }\ntr.suspect td { background: #ffd; }\n"
           "tr.pending td { color: #888; }\ntd.number { white-space: nowrap; text-align: right; }\n"
           "</style>\n</head>\n<body>\n"
        << "<h1>" << escaped(title) << "</h1>\n<p>" << rows.size() << " scans, worst first: " << counts[0]
        << " job failed, " << counts[1] << " self-check failed, " << counts[2] << " without a self-check, " << counts[3]
        << " suspect, " << counts[4] << " ok, " << counts[5] << " pending"
        << (counts[5] > 0 ? " (this page reloads every " + std::to_string(kRefreshSeconds) + " s)" : "") << ".</p>\n"
        << "<table>\n<thead>\n<tr><th>#</th><th>preview</th><th>scan</th><th>status</th><th>mean</th>"
           "<th>p95</th><th>files</th></tr>\n</thead>\n<tbody>\n";
    int position = 1;
    for (const BatchIndexRow& row : rows) writeRow(out, row, position++, index_folder);
    out << "</tbody>\n</table>\n</body>\n</html>\n";
  });
}

}  // namespace humanfit
