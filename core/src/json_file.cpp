#include "humanfit/core/json_file.h"

#include <nlohmann/json.hpp>

#include "humanfit/core/atomic_file.h"

namespace humanfit {

void writeJsonFile(const std::string& path, const nlohmann::json& document) {
  writeFileAtomically(path, [&](std::ostream& out) { out << document.dump(2) << "\n"; });
}

}  // namespace humanfit
