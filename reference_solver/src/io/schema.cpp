#include "schema.hpp"

#include <stdexcept>

namespace dem2d {

static const char* const kChecks[] = {
    "choices", "min", "max", "greater_than", "less_than", "max_key", "length",
    "min_length", "each_min", "each_max", "each_greater_than", "each_max_key", "increasing"};

const Value* Key::check(const std::string& name) const {
  for (auto& c : checks)
    if (c.first == name) return &c.second;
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
  if (when_in.empty()) return *when_key + " = " + show(when_equals);
  std::string t = *when_key + " in [";
  for (std::size_t k = 0; k < when_in.size(); ++k) t += (k ? ", " : "") + show(when_in[k]);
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

static std::vector<std::string> strings(const Value* v) {
  std::vector<std::string> out;
  if (v)
    for (auto& e : v->arr) out.push_back(e.s);
  return out;
}

static double fraction(const Value& f) {
  return static_cast<double>(f.arr.at(0).i) / static_cast<double>(f.arr.at(1).i);
}

Schema parse_schema(const std::string& text) {
  std::string err;
  auto raw = parse_toml(text, err);
  if (!raw) throw std::runtime_error("embedded schema: " + err);
  Schema s;
  s.raw = *raw;
  s.tables.push_back(Table{"", "top level", true, {}, {}, false});
  for (auto& t : raw->find("table")->arr) {
    Table tb;
    tb.path = t.find("path")->s;
    tb.doc = t.find("doc")->s;
    if (auto* v = t.find("required")) tb.required = v->b;
    if (auto* v = t.find("one_of"))
      for (auto& g : v->arr) tb.one_of.push_back(strings(&g));
    tb.same_length = strings(t.find("same_length"));
    if (auto* v = t.find("defaults_when_absent")) tb.defaults_when_absent = v->b;
    s.tables.push_back(tb);
  }
  for (auto& k : raw->find("key")->arr) {
    Key key;
    key.path = k.find("path")->s;
    key.type = k.find("type")->s;
    key.doc = k.find("doc")->s;
    if (auto* v = k.find("unit")) key.unit = v->s;
    if (auto* v = k.find("required")) key.required = v->b;
    if (auto* v = k.find("default")) key.default_value = *v;
    if (auto* v = k.find("when")) {
      key.when_key = v->find("key")->s;
      if (auto* in = v->find("in")) key.when_in = in->arr;
      else key.when_equals = *v->find("equals");
    }
    for (const char* c : kChecks)
      if (auto* v = k.find(c)) key.checks.emplace_back(c, *v);
    s.keys.push_back(key);
  }
  auto* rules = raw->find("rules");
  s.overlap_tolerance = rules->find("overlap_tolerance")->as_double();
  s.wall_tolerance = rules->find("wall_tolerance")->as_double();
  s.max_history_rows = rules->find("max_history_rows")->i;
  s.max_snapshots = rules->find("max_snapshots")->i;
  s.max_steps = rules->find("max_steps")->as_double();
  s.name_characters = rules->find("name_characters")->s;
  s.name_max_length = rules->find("name_max_length")->i;
  for (auto& [name, p] : raw->find("pattern")->tbl) {
    std::vector<Fragment> frags;
    for (auto& f : p.find("fragments")->arr)
      frags.push_back({fraction(*f.find("r")), fraction(*f.find("x")), fraction(*f.find("y"))});
    s.patterns[name] = frags;
  }
  auto* out = raw->find("output");
  s.output_format = static_cast<int>(out->find("format")->i);
  s.history_columns = strings(out->find("history_columns"));
  s.breakage_columns = strings(out->find("breakage_columns"));
  s.grains_columns = strings(out->find("grains_columns"));
  s.contacts_columns = strings(out->find("contacts_columns"));
  return s;
}

const Schema& schema() {
  static const Schema s = parse_schema(kSchemaText);
  return s;
}

}  // namespace dem2d
