#include "makehuman_targets.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "humanfit/core/error.h"
#include "makehuman_assets.h"
#include "humanfit/core/parallel_for.h"

namespace humanfit {
namespace makehuman {
namespace {

const char* const kTargetExtension = ".target.gz";

// The target file name prefix of each combination of macro.json.
std::string combinationPrefix(const std::string& combination, const std::string& path) {
  static const std::map<std::string, std::string> prefixes = {
      {"racegenderage", "macrodetails/"},
      {"genderagemuscleweight", "macrodetails/universal-"},
      {"genderagemuscleweightproportions", "macrodetails/proportions/"},
      {"genderagemuscleweightheight", "macrodetails/height/"},
      {"genderagemuscleweightcupsizefirmness", "breast/"},
  };
  const auto found = prefixes.find(combination);
  if (found == prefixes.end()) {
    throw Error("'" + path + "': unknown macro combination '" + combination +
                "' (expected racegenderage, genderagemuscleweight, "
                "genderagemuscleweightproportions, genderagemuscleweightheight or "
                "genderagemuscleweightcupsizefirmness)");
  }
  return found->second;
}

// The boundary between two parts of a macro variable whose file limits are `highest` (of
// the lower part) and `lowest` (of the upper part): their midpoint, rounded to the nearest
// 1/64 to undo the files' margins (0.1874998 / 0.1874999 -> 3/16, 0.49998 / 0.49999 -> 1/2,
// 0.49 / 0.51 -> 1/2), which gives MakeHuman's breakpoints exactly.
double nominalBoundary(double highest, double lowest) { return std::round(32.0 * (highest + lowest)) / 64.0; }

bool isLineEnd(const char* text) {
  while (*text == ' ' || *text == '\t' || *text == '\r') ++text;
  return *text == '\0' || *text == '\n' || *text == '#';
}

// Parses a decimal number ("-.016", "3", "1.5e-3") at `cursor`, advancing it; false if
// there is none. Hand-written because the 5 million numbers of the macro targets make
// strtof the slowest part of reading them.
bool parseDecimal(const char*& cursor, double& value) {
  const char* p = cursor;
  while (*p == ' ' || *p == '\t') ++p;
  bool negative = false;
  if (*p == '-' || *p == '+') negative = *p++ == '-';
  double number = 0;
  int digits = 0;
  while (*p >= '0' && *p <= '9') {
    number = 10.0 * number + (*p++ - '0');
    ++digits;
  }
  if (*p == '.') {
    ++p;
    double scale = 0.1;
    while (*p >= '0' && *p <= '9') {
      number += scale * (*p++ - '0');
      scale *= 0.1;
      ++digits;
    }
  }
  if (digits == 0) return false;
  if (*p == 'e' || *p == 'E') {
    char* end = nullptr;
    const long exponent = std::strtol(p + 1, &end, 10);
    if (end == p + 1) return false;
    number *= std::pow(10.0, static_cast<double>(exponent));
    p = end;
  }
  if (*p != '\0' && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n' && *p != '#') return false;
  value = negative ? -number : number;
  cursor = p;
  return true;
}

// The whole decompressed content of a gzip file.
std::string readGzipFile(const std::string& path) {
  gzFile file = gzopen(path.c_str(), "rb");
  if (file == nullptr) throw Error("cannot open the target file '" + path + "'");
  std::string content;
  char buffer[1 << 16];
  int read = 0;
  while ((read = gzread(file, buffer, sizeof(buffer))) > 0) content.append(buffer, static_cast<std::size_t>(read));
  int error_number = Z_OK;
  const std::string message = gzerror(file, &error_number);
  gzclose(file);
  if (read < 0 || (error_number != Z_OK && error_number != Z_STREAM_END)) {
    throw Error("cannot read the target file '" + path + "': " + message);
  }
  return content;
}

}  // namespace

Target readTarget(const std::string& path, int num_vertices) {
  const std::string content = readGzipFile(path);
  Target target;
  int line_number = 0;
  std::size_t line_start = 0;
  while (line_start < content.size()) {
    std::size_t line_end = content.find('\n', line_start);
    if (line_end == std::string::npos) line_end = content.size();
    ++line_number;
    const char* line = content.c_str() + line_start;
    const std::size_t line_begin = line_start;
    line_start = line_end + 1;
    if (isLineEnd(line)) continue;
    const auto lineText = [&] {
      std::string text = content.substr(line_begin, line_end - line_begin);
      if (!text.empty() && text.back() == '\r') text.pop_back();
      return text;
    };
    const char* cursor = line;
    double values[4];
    bool valid = true;
    for (int k = 0; k < 4 && valid; ++k) valid = parseDecimal(cursor, values[k]);
    valid = valid && isLineEnd(cursor) && values[0] == std::floor(values[0]);
    if (!valid) {
      throw Error("target file '" + path + "', line " + std::to_string(line_number) +
                  ": expected 'vertex dx dy dz', found '" + lineText() + "'");
    }
    if (values[0] < 0 || values[0] >= num_vertices) {
      throw Error("target file '" + path + "', line " + std::to_string(line_number) + ": vertex index in '" +
                  lineText() + "' is outside 0.." + std::to_string(num_vertices - 1));
    }
    target.vertices.push_back(static_cast<int>(values[0]));
    for (int c = 1; c <= 3; ++c) target.offsets.push_back(static_cast<float>(values[c] * kMetresPerAssetUnit));
  }
  return target;
}

TargetLibrary::TargetLibrary(const std::string& targets_directory, int num_vertices)
    : directory_(targets_directory), num_vertices_(num_vertices) {
  requireAssetsDirectory(targets_directory);
  const std::string extension = kTargetExtension;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(targets_directory)) {
    if (!entry.is_regular_file()) continue;
    std::string name = std::filesystem::relative(entry.path(), targets_directory).generic_string();
    if (name.size() <= extension.size() ||
        name.compare(name.size() - extension.size(), extension.size(), extension) != 0) {
      continue;
    }
    name.resize(name.size() - extension.size());
    names_.insert(name);
  }
}

void TargetLibrary::load(const std::set<std::string>& names) {
  std::vector<std::string> missing;
  for (const std::string& name : names) {
    if (!contains(name)) throw Error("no target file '" + directory_ + "/" + name + kTargetExtension + "'");
    if (loaded_.count(name) == 0) missing.push_back(name);
  }
  std::vector<std::shared_ptr<const Target>> targets(missing.size());
  // Interleaved halves balance the two threads (file sizes vary with the name's order).
  const int count = static_cast<int>(missing.size());
  parallelFor(2, 1, [&](int begin, int end) {
    for (int part = begin; part < end; ++part) {
      for (int i = part; i < count; i += 2) {
        targets[i] =
            std::make_shared<const Target>(readTarget(directory_ + "/" + missing[i] + kTargetExtension, num_vertices_));
      }
    }
  });
  for (std::size_t i = 0; i < missing.size(); ++i) loaded_[missing[i]] = targets[i];
}

const Target& TargetLibrary::get(const std::string& name) const {
  const auto found = loaded_.find(name);
  if (found == loaded_.end()) throw Error("target '" + name + "' was not loaded");
  return *found->second;
}

MacroDefinition readMacroDefinition(const std::string& path) {
  const nlohmann::json json = readJsonFile(path);
  MacroDefinition definition;
  try {
    for (const auto& [name, description] : json.at("macrotargets").items()) {
      MacroVariable variable;
      variable.name = name;
      std::vector<double> lowest;
      std::vector<double> highest;
      for (const auto& part_json : description.at("parts")) {
        MacroPart part;
        part.low_label = part_json.at("low").get<std::string>();
        part.high_label = part_json.at("high").get<std::string>();
        lowest.push_back(part_json.at("lowest").get<double>());
        highest.push_back(part_json.at("highest").get<double>());
        variable.parts.push_back(part);
      }
      if (variable.parts.empty()) throw Error("'" + path + "', macro '" + name + "': no parts");
      for (std::size_t p = 0; p < variable.parts.size(); ++p) {
        variable.parts[p].begin = p == 0 ? 0.0 : nominalBoundary(highest[p - 1], lowest[p]);
        variable.parts[p].end = p + 1 == variable.parts.size() ? 1.0 : nominalBoundary(highest[p], lowest[p + 1]);
        if (!(variable.parts[p].end > variable.parts[p].begin)) {
          throw Error("'" + path + "', macro '" + name + "': parts are not increasing");
        }
      }
      definition.variables[name] = variable;
    }
    for (const auto& [name, variables] : json.at("combinations").items()) {
      MacroCombination combination;
      combination.name = name;
      combination.variables = variables.get<std::vector<std::string>>();
      combination.target_prefix = combinationPrefix(name, path);
      for (const std::string& variable : combination.variables) {
        if (variable != "race" && definition.variables.count(variable) == 0) {
          throw Error("'" + path + "', combination '" + name + "': unknown variable '" + variable + "'");
        }
      }
      definition.combinations.push_back(combination);
    }
  } catch (const nlohmann::json::exception& error) {
    throw Error("'" + path + "': expected 'macrotargets' with parts and 'combinations': " + error.what());
  }
  return definition;
}

std::vector<std::pair<std::string, double>> macroLabelWeights(const MacroVariable& variable, double value) {
  value = std::clamp(value, 0.0, 1.0);
  for (const MacroPart& part : variable.parts) {
    if (value > part.end && &part != &variable.parts.back()) continue;
    const double t = std::clamp((value - part.begin) / (part.end - part.begin), 0.0, 1.0);
    std::vector<std::pair<std::string, double>> weights;
    if (1.0 - t > 0.0) weights.emplace_back(part.low_label, 1.0 - t);
    if (t > 0.0) weights.emplace_back(part.high_label, t);
    return weights;
  }
  return {};
}

std::vector<LocalModifier> readLocalModifiers(const std::string& path, const TargetLibrary& library) {
  static const std::vector<std::string> regions = {"arms",     "legs",   "torso", "hip", "stomach",
                                                   "buttocks", "pelvis", "neck",  "head"};
  const nlohmann::json json = readJsonFile(path);
  std::vector<LocalModifier> modifiers;
  try {
    for (const std::string& region : regions) {
      for (const auto& category : json.at(region).at("categories")) {
        if (!category.contains("opposites")) continue;  // single shapes (head-oval, ...)
        const std::string name = category.at("name").get<std::string>();
        if (region == "head" &&
            (name.find("-trans-") != std::string::npos || name.find("-angle-") != std::string::npos)) {
          continue;
        }
        const nlohmann::json& opposites = category.at("opposites");
        LocalModifier modifier;
        modifier.name = region + "/" + name;
        for (const char* side : {"unsided", "left", "right"}) {
          const std::string decrease = opposites.at(std::string("negative-") + side).get<std::string>();
          const std::string increase = opposites.at(std::string("positive-") + side).get<std::string>();
          if (!decrease.empty()) modifier.decrease_targets.push_back(region + "/" + decrease);
          if (!increase.empty()) modifier.increase_targets.push_back(region + "/" + increase);
        }
        for (const auto* list : {&modifier.decrease_targets, &modifier.increase_targets}) {
          for (const std::string& target : *list) {
            if (!library.contains(target)) {
              throw Error("'" + path + "', modifier '" + modifier.name + "': target file '" + target +
                          kTargetExtension + "' does not exist in the targets folder");
            }
          }
        }
        if (modifier.decrease_targets.empty() && modifier.increase_targets.empty()) continue;
        modifiers.push_back(modifier);
      }
    }
  } catch (const nlohmann::json::exception& error) {
    throw Error("'" + path + "': expected region objects with 'categories': " + error.what());
  }
  return modifiers;
}

}  // namespace makehuman
}  // namespace humanfit
