// The batch summary as CSV, quoted per RFC 4180 (Shafranovich 2005, section 2): records
// end in CRLF; a field containing a comma, a double quote, CR or LF is enclosed in double
// quotes, and each double quote inside it is doubled.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <ostream>

#include "humanfit/core/atomic_file.h"
#include "humanfit/core/error.h"
#include "humanfit/registration/batch.h"

namespace humanfit {
namespace {

std::string csvField(const std::string& value) {
  if (value.find_first_of(",\"\r\n") == std::string::npos) return value;
  std::string quoted = "\"";
  for (char c : value) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

void writeRecord(std::ostream& stream, const std::vector<std::string>& fields) {
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) stream << ',';
    stream << csvField(fields[i]);
  }
  stream << "\r\n";
}

std::string fixedDecimals(double value) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.3f", value);
  return text;
}

}  // namespace

void writeBatchSummaryCsv(const std::string& path, const BatchSummary& summary) {
  const std::vector<std::string>& fixed = batchSummaryFixedColumns();
  std::vector<std::string> extra_keys;
  std::map<std::string, std::size_t> column_of_key;
  for (const BatchItemResult& result : summary.results) {
    for (const auto& [key, value] : result.fields) {
      if (std::find(fixed.begin(), fixed.end(), key) != fixed.end()) {
        throw Error("batch summary '" + path + "': the field '" + key + "' of scan '" + result.item.scan_path +
                    "' has the name of a fixed column");
      }
      if (column_of_key.emplace(key, extra_keys.size()).second) extra_keys.push_back(key);
    }
  }

  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code error;
    std::filesystem::create_directories(parent, error);
    if (error) {
      throw Error("cannot create the folder '" + parent.string() + "' for the batch summary '" + path +
                  "': " + error.message());
    }
  }

  writeFileAtomically(path, [&](std::ostream& stream) {
    std::vector<std::string> header = fixed;
    header.insert(header.end(), extra_keys.begin(), extra_keys.end());
    writeRecord(stream, header);
    for (const BatchItemResult& result : summary.results) {
      std::vector<std::string> record = {std::to_string(result.item.index),
                                         std::to_string(result.item.line),
                                         result.item.scan_path,
                                         result.item.output_dir,
                                         batchStatusName(result.status),
                                         fixedDecimals(result.seconds),
                                         result.message,
                                         result.resumed ? "yes" : "no"};
      record.resize(header.size());
      for (const auto& [key, value] : result.fields) record[fixed.size() + column_of_key.at(key)] = value;
      writeRecord(stream, record);
    }
  });
}

}  // namespace humanfit
