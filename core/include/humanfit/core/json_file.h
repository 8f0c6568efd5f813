#pragma once
// Writing a JSON document to a file: indented by two spaces, ending in a newline, written
// atomically (core/atomic_file.h), so a reader never sees half a document.

#include <nlohmann/json_fwd.hpp>
#include <string>

namespace humanfit {

void writeJsonFile(const std::string& path, const nlohmann::json& document);

}  // namespace humanfit
