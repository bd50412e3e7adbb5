// Scene format v1: read a TOML scene, apply --set overrides, validate against the
// embedded schema. Same rules, same order, same messages as comparison/scene.py:
// TOML syntax, overrides, unknown tables/keys, required tables, types and bounds,
// effective values (defaults, `when`, required keys), table groups, cross-key bounds,
// grains file, grain geometry. Every failure throws SceneError (exit status 2).
#pragma once
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "errors.hpp"
#include "value.hpp"

namespace dem2d {

// Position of the first byte that is not valid UTF-8 (as Python's decoder sees it), or npos.
std::size_t utf8_error(const std::string& s);

struct Scene {
  std::string path;  // as str(pathlib.Path(arg))
  std::string sha256;
  std::vector<std::string> overrides;
  std::map<std::string, Value> values;  // dotted path -> effective value; unset keys absent
  std::set<std::string> present_tables;
  std::vector<double> x, y, radius;
  std::optional<std::string> grains_file, grains_sha256;
  std::vector<std::string> warnings;

  bool has(const std::string& key) const { return values.count(key) > 0; }
  bool has_table(const std::string& t) const { return present_tables.count(t) > 0; }
  double num(const std::string& key) const { return values.at(key).as_double(); }
  long long integer(const std::string& key) const { return values.at(key).i; }
  const std::string& str(const std::string& key) const { return values.at(key).s; }
  bool flag(const std::string& key) const { return values.at(key).b; }
  const std::string& name() const { return str("name"); }
};

// Parses `key.path=value` as comparison/overrides.py does.
std::pair<std::string, Value> parse_override(const std::string& item);

// Validates a parsed (and overridden) scene; origins maps a key path to its --set item.
void validate_raw(const Value& raw, const std::string& file,
                  const std::map<std::string, std::string>& origins, Scene& out);

Scene load_scene(const std::string& path, const std::vector<std::string>& sets);

// Reads a whole file; throws std::runtime_error with strerror text.
std::string read_file(const std::string& path);

}  // namespace dem2d
