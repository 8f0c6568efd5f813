#pragma once
// The register command's --config file: RegistrationOptions overrides by section.

#include <nlohmann/json.hpp>
#include <string>

#include "humanfit/registration/registration.h"

namespace humanfit::cli {

extern const char* const kRegistrationConfigHelp;

// `options` with the fields the JSON object `config` names replaced; `where` (the file)
// names it in error messages. An unknown key is an error.
void applyRegistrationConfig(const nlohmann::json& config, const std::string& where, RegistrationOptions& options);

}  // namespace humanfit::cli
