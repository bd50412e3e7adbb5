// scenes/schema.toml, embedded at build time: keys, tables, rules, patterns, output columns.
// Mirrors comparison/schema.py.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "toml_node.hpp"

namespace dem2d {

extern const char* const kSchemaText;  // generated from scenes/schema.toml

struct Key {
  std::string path, type, doc, unit;
  bool required = false;
  // Nodes of the parsed schema (Schema::raw), which lives as long as the program.
  const toml::node* default_value = nullptr;
  std::optional<std::string> when_key;
  const toml::node* when_equals = nullptr;  // when = { key, equals }
  std::vector<const toml::node*> when_in;   // when = { key, in = [...] } (then no equals)
  std::string when_text() const;   // 'k = "v"' or 'k in ["a", "b"]', as in messages
  std::vector<std::pair<std::string, const toml::node*>> checks;  // name -> bound
  const toml::node* check(const std::string& name) const;
  std::string table() const;  // "piston" for "piston.velocity", "" at top level
  std::string leaf() const;
};

struct Table {
  std::string path, doc;
  bool required = false;
  std::vector<std::vector<std::string>> one_of;
  std::vector<std::string> same_length;
  bool defaults_when_absent = false;
};

struct Fragment {
  double r, x, y;  // relative to the parent radius
};

struct Schema {
  Schema() = default;
  Schema(const Schema&) = delete;  // keys point into raw
  Schema(Schema&&) = default;      // (toml++ nodes keep their addresses when moved)
  std::vector<Key> keys;      // declaration order
  std::vector<Table> tables;  // "" first, then declaration order
  double overlap_tolerance = 0, wall_tolerance = 0;
  long long max_history_rows = 0, name_max_length = 0, max_snapshots = 0;
  double max_steps = 0;
  std::string name_characters;
  std::map<std::string, std::vector<Fragment>> patterns;
  std::vector<std::string> history_columns, breakage_columns, grains_columns, contacts_columns;
  int output_format = 1;
  toml::table raw;

  const Key* key(const std::string& path) const;
  const Table* table(const std::string& path) const;
  std::vector<const Key*> keys_in(const std::string& table) const;
  // Direct sub-tables of `table` by relative name, as comparison/schema.py's subtables_of
  // (which, at the top level, also lists the top-level table itself under the name "").
  std::vector<std::pair<std::string, const Table*>> subtables_of(const std::string& table) const;
};

const Schema& schema();  // parsed once from kSchemaText
Schema parse_schema(const std::string& text);

}  // namespace dem2d
