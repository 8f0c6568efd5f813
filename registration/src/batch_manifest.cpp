// Reading a batch manifest and splitting it into shards (see batch.h for the format).

#include <cctype>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>

#include "humanfit/core/error.h"
#include "humanfit/registration/batch.h"

namespace humanfit {
namespace {

namespace fs = std::filesystem;

std::string trimmed(const std::string& text) {
  const char* blanks = " \t\r\n\f\v";
  const std::size_t begin = text.find_first_not_of(blanks);
  if (begin == std::string::npos) return "";
  const std::size_t end = text.find_last_not_of(blanks);
  return text.substr(begin, end - begin + 1);
}

struct ManifestLine {
  int line = 0;
  fs::path path;  // resolved and lexically normal
  std::string stem;
};

// The scan lines of the manifest, resolved; throws on unreadable files and bad lines.
std::vector<ManifestLine> readScanLines(const std::string& manifest_path) {
  std::error_code error;
  if (fs::is_directory(manifest_path, error)) {
    throw Error("manifest '" + manifest_path + "' is a folder, not a text file listing scans");
  }
  std::ifstream stream(manifest_path);
  if (!stream) throw Error("cannot open manifest '" + manifest_path + "' (does the file exist?)");
  const fs::path folder = fs::path(manifest_path).parent_path();
  std::vector<ManifestLine> lines;
  std::map<fs::path, int> line_of_path;
  std::string text;
  for (int line = 1; std::getline(stream, text); ++line) {
    const std::string entry = trimmed(text);
    if (entry.empty() || entry[0] == '#') continue;
    const fs::path given(entry);
    const fs::path path = (given.is_absolute() ? given : folder / given).lexically_normal();
    const fs::path name = path.filename();
    if (name.empty() || name == "." || name == "..") {
      throw Error("manifest '" + manifest_path + "' line " + std::to_string(line) + ": '" + entry +
                  "' names a folder, not a scan file");
    }
    const auto [previous, inserted] = line_of_path.emplace(path, line);
    if (!inserted) {
      throw Error("manifest '" + manifest_path + "' lists the scan '" + path.string() + "' twice, on line " +
                  std::to_string(previous->second) + " and line " + std::to_string(line) + "; remove one of them");
    }
    lines.push_back({line, path, path.stem().string()});
  }
  if (stream.bad()) throw Error("error while reading manifest '" + manifest_path + "'");
  if (lines.empty()) {
    throw Error("manifest '" + manifest_path +
                "' lists no scans (every line is blank or a '#' comment); put one scan path per line");
  }
  return lines;
}

// Output names: each scan's stem, the later scans of a shared stem suffixed _2, _3, ...
// All first-come stems are reserved before suffixing, so a scan really named "a_2" keeps
// its name even when it comes after two scans named "a".
std::vector<std::string> uniqueOutputNames(const std::vector<ManifestLine>& lines) {
  std::set<std::string> taken;
  std::vector<bool> keeps_stem(lines.size(), false);
  for (std::size_t i = 0; i < lines.size(); ++i) keeps_stem[i] = taken.insert(lines[i].stem).second;
  std::vector<std::string> names(lines.size());
  // Per stem, the first suffix not yet tried: a name once taken stays taken, so each scan of
  // a shared stem resumes where the one before stopped (linear in the scans, not quadratic).
  std::map<std::string, int> next_suffix;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (keeps_stem[i]) {
      names[i] = lines[i].stem;
      continue;
    }
    int& suffix = next_suffix.emplace(lines[i].stem, 2).first->second;
    for (;; ++suffix) {
      const std::string candidate = lines[i].stem + "_" + std::to_string(suffix);
      if (taken.insert(candidate).second) {
        names[i] = candidate;
        ++suffix;
        break;
      }
    }
  }
  return names;
}

// A non-negative decimal integer that fits an int, or -1.
long long parseCount(const std::string& digits) {
  if (digits.empty() || digits.size() > 9) return -1;
  for (char c : digits) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return -1;
  }
  return std::stoll(digits);
}

void checkShard(const Shard& shard, const std::string& quoted) {
  if (shard.count < 1) throw Error("shard " + quoted + ": the shard count must be at least 1");
  if (shard.index < 0 || shard.index >= shard.count) {
    throw Error("shard " + quoted + ": the shard index must be in 0.." + std::to_string(shard.count - 1) +
                " (shards are 0-based: I/N with 0 <= I < N)");
  }
}

}  // namespace

std::vector<BatchItem> readManifest(const std::string& manifest_path, const std::string& output_root) {
  const std::vector<ManifestLine> lines = readScanLines(manifest_path);
  const std::vector<std::string> names = uniqueOutputNames(lines);
  std::vector<BatchItem> items;
  items.reserve(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    items.push_back(
        {static_cast<int>(i), lines[i].line, lines[i].path.string(), (fs::path(output_root) / names[i]).string()});
  }
  return items;
}

Shard parseShard(const std::string& text) {
  const std::string quoted = "'" + text + "'";
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) {
    throw Error("shard " + quoted + ": expected I/N, e.g. 0/4 for the first of four shards (0-based)");
  }
  const long long index = parseCount(text.substr(0, slash));
  const long long count = parseCount(text.substr(slash + 1));
  if (index < 0 || count < 0) {
    throw Error("shard " + quoted +
                ": expected I/N with I and N non-negative whole numbers, e.g. 0/4 for the first of four shards "
                "(0-based)");
  }
  const Shard shard{static_cast<int>(index), static_cast<int>(count)};
  checkShard(shard, quoted);
  return shard;
}

std::vector<BatchItem> selectShard(const std::vector<BatchItem>& items, const Shard& shard) {
  checkShard(shard, "'" + std::to_string(shard.index) + "/" + std::to_string(shard.count) + "'");
  std::vector<BatchItem> selected;
  for (const BatchItem& item : items) {
    if (item.index % shard.count == shard.index) selected.push_back(item);
  }
  return selected;
}

std::string batchSummaryPath(const std::string& output_root, const Shard& shard) {
  const fs::path root(output_root);
  if (shard.count == 1) return (root / "summary.csv").string();
  return (root / ("summary-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".csv")).string();
}

}  // namespace humanfit
