#pragma once
// Parsing the JSON files users give (pose files, skeleton maps, pose priors, the CLI's
// --config, --landmarks and parameter files): nesting deeper than kMaxJsonDepth is
// refused while parsing, so that nothing later (printing a value in a message, reading
// it) recurses once per level of a hostile file and overflows the stack.

#include <nlohmann/json.hpp>
#include <string>

namespace humanfit::internal {

// Deeper than any file humanfit reads (they nest 3 or 4 levels).
constexpr int kMaxJsonDepth = 64;

// The document in `text`; throws humanfit::Error "<source>: not valid JSON: <why>" for
// text that is not JSON or nests arrays and objects more than kMaxJsonDepth deep.
nlohmann::json parseJsonDocument(const std::string& text, const std::string& source);

}  // namespace humanfit::internal
