#include "humanfit/bodymodel/internal/json_document.h"

#include "humanfit/core/error.h"

namespace humanfit::internal {

nlohmann::json parseJsonDocument(const std::string& text, const std::string& source) {
  const nlohmann::json::parser_callback_t limitDepth = [&](int depth, nlohmann::json::parse_event_t event,
                                                           nlohmann::json&) {
    if ((event == nlohmann::json::parse_event_t::object_start || event == nlohmann::json::parse_event_t::array_start) &&
        depth >= kMaxJsonDepth) {
      throw Error(source + ": not valid JSON: arrays and objects nest more than " + std::to_string(kMaxJsonDepth) +
                  " levels deep");
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, limitDepth);
  } catch (const nlohmann::json::exception& error) {
    throw Error(source + ": not valid JSON: " + error.what());
  }
}

}  // namespace humanfit::internal
