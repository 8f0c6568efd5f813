#pragma once
// The one exception type of humanfit. Library code never prints or exits: it throws
// humanfit::Error with a message that says what was wrong and, where it applies, which
// file and element (line, vertex, face, array) it was found in.

#include <stdexcept>
#include <string>

namespace humanfit {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace humanfit
