// JSON through nlohmann-json (Debian nlohmann-json3-dev): members keep insertion order.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

namespace dem2d {

using Json = nlohmann::ordered_json;

// Indented by 2 like json.dump(indent=2); NaN and Inf are written as null (nlohmann's
// rule), bytes that are not UTF-8 (a path, say) as U+FFFD rather than an exception.
inline std::string json_text(const Json& j) {
  return j.dump(2, ' ', false, Json::error_handler_t::replace);
}

}  // namespace dem2d
