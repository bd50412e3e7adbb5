// Scene format v1: read a TOML scene, apply --set overrides, validate against the
// embedded schema, the rules comparison/scene.py follows in the same order (each in its
// own words): TOML syntax, overrides, unknown tables/keys, required tables, types and
// bounds, effective values (defaults, `when`, required keys), table groups, cross-key
// bounds, grains file, grain geometry. Every failure throws SceneError (exit status 2).
#pragma once
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "errors.hpp"
#include "toml_node.hpp"

namespace dem2d {

// Position of the first byte that is not valid UTF-8 (as Python's decoder sees it), or npos.
std::size_t utf8_error(const std::string& s);

struct Scene {
  std::string path;  // as str(pathlib.Path(arg))
  std::string sha256;
  std::vector<std::string> overrides;
  // dotted path -> effective value (a node of `doc` or a schema default); unset keys absent
  std::map<std::string, const toml::node*> values;
  std::shared_ptr<toml::table> doc;  // the scene file after the --set items
  std::set<std::string> present_tables;
  std::vector<double> x, y, radius;
  std::optional<std::string> grains_file, grains_sha256;
  std::vector<std::string> warnings;

  bool has(const std::string& key) const { return values.count(key) > 0; }
  bool has_table(const std::string& t) const { return present_tables.count(t) > 0; }
  const toml::node& at(const std::string& key) const { return *values.at(key); }
  double num(const std::string& key) const { return as_double(at(key)); }
  long long integer(const std::string& key) const { return at(key).as_integer()->get(); }
  const std::string& str(const std::string& key) const { return at(key).as_string()->get(); }
  bool flag(const std::string& key) const { return at(key).as_boolean()->get(); }
  std::vector<double> numbers(const std::string& key) const;  // a number-array key
  const std::string& name() const { return str("name"); }
};

// Parses `key.path=value` as comparison/overrides.py does: the value is TOML, or a bare
// word taken as a string. Returns the path and a table holding the value under "v".
std::pair<std::string, toml::table> parse_override(const std::string& item);

// Validates a parsed (and overridden) scene; origins maps a key path to its --set item.
void validate_raw(const toml::table& raw, const std::string& file,
                  const std::map<std::string, std::string>& origins, Scene& out);

Scene load_scene(const std::string& path, const std::vector<std::string>& sets);

// Reads a whole file; throws std::runtime_error with strerror text.
std::string read_file(const std::string& path);

}  // namespace dem2d
