#include "value.hpp"

#include <algorithm>
#include <toml++/toml.h>

#include "pyfmt.hpp"

namespace dem2d {

const Value* Value::find(const std::string& key) const {
  for (auto& kv : tbl)
    if (kv.first == key) return &kv.second;
  return nullptr;
}

Value* Value::find(const std::string& key) {
  for (auto& kv : tbl)
    if (kv.first == key) return &kv.second;
  return nullptr;
}

Value& Value::set(const std::string& key, Value v) {
  if (Value* old = find(key)) {
    *old = std::move(v);
    return *old;
  }
  tbl.emplace_back(key, std::move(v));
  return tbl.back().second;
}

std::string show(const Value& v) {
  switch (v.kind) {
    case Value::Kind::Bool: return v.b ? "true" : "false";
    case Value::Kind::Int: return py_repr(v.i);
    case Value::Kind::Float: return py_repr(v.f);
    case Value::Kind::String: return "\"" + v.s + "\"";
    case Value::Kind::Array: return "an array";
    case Value::Kind::Table: return "a table";
    case Value::Kind::Other: return v.s;
  }
  return "";
}

bool py_equal(const Value& a, const Value& b) {
  auto numeric = [](const Value& v) {
    return v.kind == Value::Kind::Bool || v.kind == Value::Kind::Int ||
           v.kind == Value::Kind::Float;
  };
  if (numeric(a) && numeric(b)) {
    auto d = [](const Value& v) {
      return v.kind == Value::Kind::Bool ? (v.b ? 1.0 : 0.0) : v.as_double();
    };
    if (a.kind != Value::Kind::Float && b.kind != Value::Kind::Float) {
      auto n = [](const Value& v) { return v.kind == Value::Kind::Bool ? (v.b ? 1 : 0) : v.i; };
      return n(a) == n(b);
    }
    return d(a) == d(b);
  }
  if (a.kind != b.kind) return false;
  switch (a.kind) {
    case Value::Kind::String: return a.s == b.s;
    case Value::Kind::Array:
      if (a.arr.size() != b.arr.size()) return false;
      for (size_t k = 0; k < a.arr.size(); ++k)
        if (!py_equal(a.arr[k], b.arr[k])) return false;
      return true;
    case Value::Kind::Table:
      if (a.tbl.size() != b.tbl.size()) return false;
      for (auto& kv : a.tbl) {
        const Value* o = b.find(kv.first);
        if (!o || !py_equal(kv.second, *o)) return false;
      }
      return true;
    default: return false;
  }
}

namespace {

Value convert(const toml::node& n);

Value convert_table(const toml::table& t) {
  // toml++ keeps keys sorted; tomllib keeps document order: sort by source position.
  std::vector<std::pair<const toml::key*, const toml::node*>> items;
  for (auto& [k, v] : t) items.emplace_back(&k, &v);
  std::stable_sort(items.begin(), items.end(), [](auto& a, auto& b) {
    auto pa = a.first->source().begin, pb = b.first->source().begin;
    if (pa.line != pb.line) return pa.line < pb.line;
    return pa.column < pb.column;
  });
  Value out = Value::table();
  for (auto& [k, v] : items) out.tbl.emplace_back(std::string(k->str()), convert(*v));
  return out;
}

Value convert(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return convert_table(*n.as_table());
    case toml::node_type::array: {
      Value a = Value::array();
      for (auto& e : *n.as_array()) a.arr.push_back(convert(e));
      return a;
    }
    case toml::node_type::string: return Value::string(std::string(n.as_string()->get()));
    case toml::node_type::integer: return Value::integer(n.as_integer()->get());
    case toml::node_type::floating_point: return Value::number(n.as_floating_point()->get());
    case toml::node_type::boolean: return Value::boolean(n.as_boolean()->get());
    case toml::node_type::date: { Value v; v.kind = Value::Kind::Other; v.s = "date"; return v; }
    case toml::node_type::time: { Value v; v.kind = Value::Kind::Other; v.s = "time"; return v; }
    case toml::node_type::date_time: {
      Value v; v.kind = Value::Kind::Other; v.s = "datetime"; return v;
    }
    default: { Value v; v.kind = Value::Kind::Other; v.s = "object"; return v; }
  }
}

}  // namespace

std::optional<Value> parse_toml(const std::string& text, std::string& error) {
  try {
    toml::table t = toml::parse(text);
    return convert_table(t);
  } catch (const toml::parse_error& e) {
    auto& b = e.source().begin;
    error = std::string(e.description()) + " (at line " + std::to_string(b.line) +
            ", column " + std::to_string(b.column) + ")";
    return std::nullopt;
  }
}

}  // namespace dem2d
