// A minimal JSON value and writer for run.json (floats as Python's json.dump writes them).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace dem2d {

struct Json {
  enum class Kind { Null, Bool, Int, Float, String, Array, Object } kind = Kind::Null;
  bool b = false;
  std::int64_t i = 0;
  double f = 0;
  std::string s;
  std::vector<Json> arr;
  std::vector<std::pair<std::string, Json>> obj;  // insertion order

  Json() = default;
  Json(std::nullptr_t) {}
  Json(bool v) : kind(Kind::Bool), b(v) {}
  Json(int v) : kind(Kind::Int), i(v) {}
  Json(long v) : kind(Kind::Int), i(v) {}
  Json(long long v) : kind(Kind::Int), i(v) {}
  Json(double v) : kind(Kind::Float), f(v) {}
  Json(const char* v) : kind(Kind::String), s(v) {}
  Json(std::string v) : kind(Kind::String), s(std::move(v)) {}
  static Json array() { Json j; j.kind = Kind::Array; return j; }
  static Json object() { Json j; j.kind = Kind::Object; return j; }
  Json& operator[](const std::string& k);  // object member (appended when new)
  void push(Json v) { arr.push_back(std::move(v)); }
};

// Pretty-printed like json.dump(indent=2); NaN/Inf become null (allow_nan=False would fail).
std::string to_json(const Json& j, int indent = 0);

}  // namespace dem2d
