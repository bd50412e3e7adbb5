#include "json.hpp"

#include <cmath>
#include <cstdio>

#include "pyfmt.hpp"

namespace dem2d {

Json& Json::operator[](const std::string& k) {
  kind = Kind::Object;
  for (auto& kv : obj)
    if (kv.first == k) return kv.second;
  obj.emplace_back(k, Json());
  return obj.back().second;
}

static std::string quote(const std::string& s) {
  std::string o = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\r': o += "\\r"; break;
      case '\t': o += "\\t"; break;
      default:
        if (c < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", c);
          o += b;
        } else {
          o += static_cast<char>(c);
        }
    }
  }
  return o + "\"";
}

std::string to_json(const Json& j, int indent) {
  std::string pad(indent + 2, ' '), end(indent, ' ');
  switch (j.kind) {
    case Json::Kind::Null: return "null";
    case Json::Kind::Bool: return j.b ? "true" : "false";
    case Json::Kind::Int: return std::to_string(j.i);
    case Json::Kind::Float: return std::isfinite(j.f) ? py_repr(j.f) : "null";
    case Json::Kind::String: return quote(j.s);
    case Json::Kind::Array: {
      if (j.arr.empty()) return "[]";
      std::string o = "[\n";
      for (size_t k = 0; k < j.arr.size(); ++k)
        o += pad + to_json(j.arr[k], indent + 2) + (k + 1 < j.arr.size() ? ",\n" : "\n");
      return o + end + "]";
    }
    case Json::Kind::Object: {
      if (j.obj.empty()) return "{}";
      std::string o = "{\n";
      for (size_t k = 0; k < j.obj.size(); ++k)
        o += pad + quote(j.obj[k].first) + ": " + to_json(j.obj[k].second, indent + 2) +
             (k + 1 < j.obj.size() ? ",\n" : "\n");
      return o + end + "}";
    }
  }
  return "null";
}

}  // namespace dem2d
