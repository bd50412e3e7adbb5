// Bad input, formatted as comparison/errors.py does: `file: [table] key: message`.
#pragma once
#include <optional>
#include <stdexcept>
#include <string>

namespace dem2d {

class SceneError : public std::runtime_error {
 public:
  SceneError(const std::string& file, const std::optional<std::string>& key,
             const std::string& message, const std::optional<std::string>& origin = {})
      : std::runtime_error(format(file, key, message, origin)) {}

  static std::string format(const std::string& file, const std::optional<std::string>& key,
                            const std::string& message,
                            const std::optional<std::string>& origin = {}) {
    std::string where = file + ": ";
    if (key && !key->empty()) {
      auto p = key->rfind('.');
      if (p == std::string::npos)
        where += *key + ": ";
      else
        where += "[" + key->substr(0, p) + "] " + key->substr(p + 1) + ": ";
    }
    std::string text = where + message;
    if (origin) text += " (from --set " + *origin + ")";
    return text;
  }
};

}  // namespace dem2d
