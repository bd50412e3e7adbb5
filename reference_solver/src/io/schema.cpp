#include "schema.hpp"

#include <stdexcept>

namespace dem2d {

static const char* const kChecks[] = {
    "choices", "min", "max", "greater_than", "less_than", "max_key", "length",
    "min_length", "each_min", "each_max", "each_greater_than", "each_max_key", "increasing"};

const toml::node* Key::check(const std::string& name) const {
  for (auto& c : checks)
    if (c.first == name) return c.second;
  return nullptr;
}

std::string Key::table() const {
  auto p = path.rfind('.');
  return p == std::string::npos ? "" : path.substr(0, p);
}

std::string Key::leaf() const {
  auto p = path.rfind('.');
  return p == std::string::npos ? path : path.substr(p + 1);
}

std::string Key::when_text() const {
  if (!when_key) return "";
  if (when_in.empty()) return *when_key + " = " + show(*when_equals);
  std::string t = *when_key + " in [";
  for (std::size_t k = 0; k < when_in.size(); ++k) t += (k ? ", " : "") + show(*when_in[k]);
  return t + "]";
}

const Key* Schema::key(const std::string& path) const {
  for (auto& k : keys)
    if (k.path == path) return &k;
  return nullptr;
}

const Table* Schema::table(const std::string& path) const {
  for (auto& t : tables)
    if (t.path == path) return &t;
  return nullptr;
}

std::vector<const Key*> Schema::keys_in(const std::string& table) const {
  std::vector<const Key*> out;
  for (auto& k : keys)
    if (k.table() == table) out.push_back(&k);
  return out;
}

std::vector<std::pair<std::string, const Table*>> Schema::subtables_of(
    const std::string& table) const {
  std::string prefix = table.empty() ? "" : table + ".";
  std::vector<std::pair<std::string, const Table*>> out;
  for (auto& t : tables) {
    if (t.path.compare(0, prefix.size(), prefix) != 0) continue;
    std::string rest = t.path.substr(prefix.size());
    if (rest.find('.') != std::string::npos) continue;
    if (t.path == table) continue;  // a table is not its own subtable
    out.emplace_back(rest, &t);
  }
  return out;
}

static std::vector<std::string> strings(const toml::node* v) {
  std::vector<std::string> out;
  if (v)
    for (auto& e : *v->as_array()) out.push_back(e.value<std::string>().value());
  return out;
}

static double fraction(const toml::node& f) {
  auto& a = *f.as_array();
  return as_double(a[0]) / as_double(a[1]);
}

Schema parse_schema(const std::string& text) {
  Schema s;
  try {
    s.raw = toml::parse(text);
  } catch (const toml::parse_error& e) {
    throw std::runtime_error("embedded schema: " + std::string(e.description()));
  }
  const toml::table& raw = s.raw;
  auto str = [](const toml::table& t, const char* k) { return t[k].value_or(std::string()); };
  s.tables.push_back(Table{"", "top level", true, {}, {}, false});
  for (auto& n : *raw["table"].as_array()) {
    const toml::table& t = *n.as_table();
    Table tb;
    tb.path = str(t, "path");
    tb.doc = str(t, "doc");
    tb.required = t["required"].value_or(false);
    if (auto* v = t.get("one_of"))
      for (auto& g : *v->as_array()) tb.one_of.push_back(strings(&g));
    tb.same_length = strings(t.get("same_length"));
    tb.defaults_when_absent = t["defaults_when_absent"].value_or(false);
    s.tables.push_back(tb);
  }
  for (auto& n : *raw["key"].as_array()) {
    const toml::table& k = *n.as_table();
    Key key;
    key.path = str(k, "path");
    key.type = str(k, "type");
    key.doc = str(k, "doc");
    key.unit = str(k, "unit");
    key.required = k["required"].value_or(false);
    key.default_value = k.get("default");
    if (auto* w = k.get_as<toml::table>("when")) {
      key.when_key = str(*w, "key");
      if (auto* in = w->get_as<toml::array>("in"))
        for (auto& e : *in) key.when_in.push_back(&e);
      else key.when_equals = w->get("equals");
    }
    for (const char* c : kChecks)
      if (auto* v = k.get(c)) key.checks.emplace_back(c, v);
    s.keys.push_back(key);
  }
  const toml::table& rules = *raw["rules"].as_table();
  s.overlap_tolerance = as_double(*rules.get("overlap_tolerance"));
  s.wall_tolerance = as_double(*rules.get("wall_tolerance"));
  s.max_history_rows = rules["max_history_rows"].value_or(0LL);
  s.max_snapshots = rules["max_snapshots"].value_or(0LL);
  s.max_steps = as_double(*rules.get("max_steps"));
  s.name_characters = str(rules, "name_characters");
  s.name_max_length = rules["name_max_length"].value_or(0LL);
  for (auto& [name, p] : *raw["pattern"].as_table()) {
    std::vector<Fragment> frags;
    for (auto& f : *p.as_table()->get_as<toml::array>("fragments")) {
      const toml::table& ft = *f.as_table();
      frags.push_back({fraction(*ft.get("r")), fraction(*ft.get("x")), fraction(*ft.get("y"))});
    }
    s.patterns[std::string(name.str())] = frags;
  }
  const toml::table& out = *raw["output"].as_table();
  s.output_format = out["format"].value_or(1);
  s.history_columns = strings(out.get("history_columns"));
  s.breakage_columns = strings(out.get("breakage_columns"));
  s.grains_columns = strings(out.get("grains_columns"));
  s.contacts_columns = strings(out.get("contacts_columns"));
  return s;
}

const Schema& schema() {
  static const Schema s = parse_schema(kSchemaText);
  return s;
}

}  // namespace dem2d
