#pragma once
// Internal helpers of the mesh readers and writers: word splitting, strict number parsing
// (std::from_chars), the errors readers throw, and shortest round-trip number formatting
// (std::to_chars).

#include <string>
#include <string_view>
#include <vector>

namespace humanfit::detail {

// The extension of `path` in lower case with its dot (".ply"), or "" when it has none.
std::string lowercaseExtension(const std::string& path);

// The words of `line` separated by spaces, tabs or other white space, into `words`
// (cleared first; reused to avoid allocations).
void splitWords(std::string_view line, std::vector<std::string_view>& words);

// `line` up to (not including) the first `marker` character.
std::string_view stripComment(std::string_view line, char marker = '#');

// True when `line` holds only white space.
bool isBlank(std::string_view line);

// Parses all of `word` as a number; returns false when it is not one (or out of range).
// "nan" and "inf" parse (callers check finiteness where it matters).
bool parseDouble(std::string_view word, double& value);
bool parseInteger(std::string_view word, long long& value);

// Throw humanfit::Error "<path>: <message>" and "<path>: line <line>: <message>".
[[noreturn]] void failInFile(const std::string& path, const std::string& message);
[[noreturn]] void failAtLine(const std::string& path, int line, const std::string& message);

// parseDouble() of `word`, found on line `line` of `path`; throws
// "<path>: line <line>: cannot parse '<word>' as a number" when it is not one.
double parseNumberAt(const std::string& path, int line, std::string_view word);

// Appends the shortest decimal text that reads back as exactly `value`.
void appendNumber(std::string& text, double value);
void appendNumber(std::string& text, float value);
void appendInteger(std::string& text, long long value);

// "'word'" with the word cut to 40 characters, for error messages.
std::string quoted(std::string_view word);

}  // namespace humanfit::detail
