// A parsed TOML document as Python's tomllib sees it: ordered tables (document order),
// ints distinct from floats, booleans distinct from both. The validator works on this
// so that it can follow comparison/scene.py rule for rule.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace dem2d {

struct Value {
  enum class Kind { Bool, Int, Float, String, Array, Table, Other };
  Kind kind = Kind::Table;
  bool b = false;
  std::int64_t i = 0;
  double f = 0.0;
  std::string s;  // String: the text; Other: the Python type name (datetime, date, time)
  std::vector<Value> arr;
  std::vector<std::pair<std::string, Value>> tbl;  // insertion order, like a Python dict

  static Value boolean(bool v) { Value x; x.kind = Kind::Bool; x.b = v; return x; }
  static Value integer(std::int64_t v) { Value x; x.kind = Kind::Int; x.i = v; return x; }
  static Value number(double v) { Value x; x.kind = Kind::Float; x.f = v; return x; }
  static Value string(std::string v) { Value x; x.kind = Kind::String; x.s = std::move(v); return x; }
  static Value table() { return Value(); }
  static Value array() { Value x; x.kind = Kind::Array; return x; }

  bool is_table() const { return kind == Kind::Table; }
  bool is_number() const { return kind == Kind::Int || kind == Kind::Float; }  // bool excluded
  double as_double() const { return kind == Kind::Int ? static_cast<double>(i) : f; }

  const Value* find(const std::string& key) const;
  Value* find(const std::string& key);
  // Python `d[key] = v`: replaces in place (keeping the position) or appends.
  Value& set(const std::string& key, Value v);
};

// show(): a value as the Python messages print it ("fast", 3, 2.0, true, an array, a table).
std::string show(const Value& v);
// Python ==: numbers compare by value (True == 1), strings, arrays item by item.
bool py_equal(const Value& a, const Value& b);

// Parses TOML text; on a syntax error returns nullopt and sets `error`.
std::optional<Value> parse_toml(const std::string& text, std::string& error);

}  // namespace dem2d
