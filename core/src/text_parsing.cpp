#include "text_parsing.h"

#include <charconv>
#include <filesystem>

#include "humanfit/core/error.h"

namespace humanfit::detail {

std::string lowercaseExtension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& character : extension) {
    if (character >= 'A' && character <= 'Z') character = static_cast<char>(character - 'A' + 'a');
  }
  return extension;
}

namespace {
bool isSpace(char character) {
  return character == ' ' || character == '\t' || character == '\r' || character == '\v' || character == '\f' ||
         character == '\n';
}
}  // namespace

void splitWords(std::string_view line, std::vector<std::string_view>& words) {
  words.clear();
  std::size_t index = 0;
  const std::size_t size = line.size();
  while (index < size) {
    while (index < size && isSpace(line[index])) ++index;
    const std::size_t begin = index;
    while (index < size && !isSpace(line[index])) ++index;
    if (index > begin) words.push_back(line.substr(begin, index - begin));
  }
}

std::string_view stripComment(std::string_view line, char marker) {
  const std::size_t position = line.find(marker);
  return position == std::string_view::npos ? line : line.substr(0, position);
}

bool isBlank(std::string_view line) {
  for (char character : line) {
    if (!isSpace(character)) return false;
  }
  return true;
}

bool parseDouble(std::string_view word, double& value) {
  if (!word.empty() && word.front() == '+') word.remove_prefix(1);
  if (word.empty()) return false;
  const char* end = word.data() + word.size();
  const auto result = std::from_chars(word.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
}

bool parseInteger(std::string_view word, long long& value) {
  if (!word.empty() && word.front() == '+') word.remove_prefix(1);
  if (word.empty()) return false;
  const char* end = word.data() + word.size();
  const auto result = std::from_chars(word.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
}

void failInFile(const std::string& path, const std::string& message) { throw Error(path + ": " + message); }

void failAtLine(const std::string& path, int line, const std::string& message) {
  throw Error(path + ": line " + std::to_string(line) + ": " + message);
}

double parseNumberAt(const std::string& path, int line, std::string_view word) {
  double value;
  if (!parseDouble(word, value)) failAtLine(path, line, "cannot parse " + quoted(word) + " as a number");
  return value;
}

void appendNumber(std::string& text, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  text.append(buffer, result.ptr);
}

void appendNumber(std::string& text, float value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  text.append(buffer, result.ptr);
}

void appendInteger(std::string& text, long long value) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  text.append(buffer, result.ptr);
}

std::string quoted(std::string_view word) {
  if (word.size() > 40) return "'" + std::string(word.substr(0, 40)) + "...'";
  return "'" + std::string(word) + "'";
}

}  // namespace humanfit::detail
