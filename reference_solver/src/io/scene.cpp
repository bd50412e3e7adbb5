#include "scene.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <sys/stat.h>

#include "grains_csv.hpp"
#include "schema.hpp"
#include "sha256.hpp"

namespace dem2d {

namespace {

// A key named by a one_of group: its table's one_of rule, not `required`, checks it.
bool in_one_of(const Table& t, const std::string& leaf) {
  for (auto& g : t.one_of)
    for (auto& k : g)
      if (k == leaf) return true;
  return false;
}


const std::map<std::string, std::string> kTypeNames = {
    {"string", "a string"},     {"number", "a number"},
    {"integer", "an integer"},  {"boolean", "a boolean"},
    {"number-array", "an array of numbers"}};

using Origins = std::map<std::string, std::string>;

struct Ctx {
  const Schema& schema;
  const std::string& file;
  const Origins& origins;
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    auto o = origins.find(path);
    throw SceneError(file, path, message,
                     o == origins.end() ? std::optional<std::string>() : o->second);
  }
};

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (size_t k = 0; k < v.size(); ++k) s += (k ? sep : "") + v[k];
  return s;
}

std::vector<std::string> split_path(const std::string& p) {
  std::vector<std::string> parts;
  size_t k = 0;
  while (true) {
    size_t e = p.find('.', k);
    parts.push_back(p.substr(k, e == std::string::npos ? std::string::npos : e - k));
    if (e == std::string::npos) break;
    k = e + 1;
  }
  return parts;
}

// The value at a dotted path, nullptr when absent.
const toml::node* lookup(const toml::table& raw, const std::string& path) {
  const toml::node* node = &raw;
  for (auto& part : split_path(path)) {
    if (!node->is_table()) return nullptr;
    node = node->as_table()->get(part);
    if (!node) return nullptr;
  }
  return node;
}

bool table_present(const toml::table& raw, const std::string& table) {
  return table.empty() || lookup(raw, table) != nullptr;
}

const toml::array& items(const toml::node& v) { return *v.as_array(); }

void check_type(const Ctx& c, const Key& key, const toml::node& v) {
  const std::string& t = key.type;
  bool ok = false;
  if (t == "string") ok = v.is_string();
  else if (t == "boolean") ok = v.is_boolean();
  else if (t == "integer") ok = v.is_integer();
  else if (t == "number") ok = is_number(v);
  else if (t == "number-array") {
    ok = v.is_array();
    if (ok)
      for (auto& x : items(v)) ok = ok && is_number(x);
  }
  if (!ok) {
    if (t == "number-array" && v.is_array()) {
      for (auto& x : items(v))
        if (!is_number(x)) c.fail(key.path, "expected an array of numbers, got an item " + show(x));
    }
    c.fail(key.path, "expected " + kTypeNames.at(t) + ", got " + show(v));
  }
  if (t == "number" && !std::isfinite(as_double(v)))
    c.fail(key.path, "expected a finite number, got " + show(v));
  if (t == "number-array")
    for (auto& x : items(v))
      if (!std::isfinite(as_double(x))) c.fail(key.path, "expected finite numbers");
}

struct Op {
  const char* name;
  const char* text;
  std::function<bool(int)> ok;
};

const Op kScalarOps[] = {{"min", ">=", [](int s) { return s >= 0; }},
                         {"max", "<=", [](int s) { return s <= 0; }},
                         {"greater_than", ">", [](int s) { return s > 0; }},
                         {"less_than", "<", [](int s) { return s < 0; }}};
const Op kEachOps[] = {{"each_min", ">=", [](int s) { return s >= 0; }},
                       {"each_max", "<=", [](int s) { return s <= 0; }},
                       {"each_greater_than", ">", [](int s) { return s > 0; }}};

void check_bounds(const Ctx& c, const Key& key, const toml::node& v) {
  const std::string what = kTypeNames.at(key.type);
  if (const toml::node* ch = key.check("choices")) {
    bool in = false;
    for (auto& x : items(*ch)) in = in || same_value(x, v);
    if (!in) {
      std::vector<std::string> shown;
      for (auto& x : items(*ch)) shown.push_back(show(x));
      c.fail(key.path, "expected one of " + join(shown, ", ") + ", got " + show(v));
    }
  }
  for (auto& op : kScalarOps)
    if (const toml::node* b = key.check(op.name))
      if (is_number(v) && !op.ok(compare_numbers(v, *b)))
        c.fail(key.path, "expected " + what + " " + op.text + " " + show(*b) + ", got " + show(v));
  if (key.type != "number-array") return;
  const toml::array& arr = items(v);
  long long n = static_cast<long long>(arr.size());
  if (const toml::node* b = key.check("length"))
    if (n != b->value_or(0LL))
      c.fail(key.path, "expected an array of " + show(*b) + " numbers, got " + std::to_string(n));
  if (const toml::node* b = key.check("min_length"))
    if (n < b->value_or(0LL))
      c.fail(key.path, "expected at least " + show(*b) + " numbers, got " + std::to_string(n));
  for (auto& op : kEachOps)
    if (const toml::node* b = key.check(op.name))
      for (size_t k = 0; k < arr.size(); ++k)
        if (!op.ok(compare_numbers(arr[k], *b)))
          c.fail(key.path, "item " + std::to_string(k) + ": expected a number " + op.text + " " +
                               show(*b) + ", got " + show(arr[k]));
  if (const toml::node* inc = key.check("increasing"))
    if (inc->value_or(false))
      for (size_t k = 1; k < arr.size(); ++k)
        if (!(compare_numbers(arr[k], arr[k - 1]) > 0))
          c.fail(key.path, "item " + std::to_string(k) + ": expected increasing values, got " +
                               show(arr[k]) + " after " + show(arr[k - 1]));
}

void walk_unknown(const Ctx& c, const toml::table& node, const std::string& table) {
  auto known_keys = c.schema.keys_in(table);
  auto known_tables = c.schema.subtables_of(table);
  for (auto& [k, value] : node) {  // toml++'s key order: the first bad key it meets
    const std::string name(k.str());
    std::string path = table.empty() ? name : table + "." + name;
    const Table* sub = nullptr;
    for (auto& [rel, t] : known_tables)
      if (rel == name) sub = t;
    const Key* key = nullptr;
    for (auto* k : known_keys)
      if (k->leaf() == name) key = k;
    if (sub) {
      if (!value.is_table()) c.fail(path, "expected a table, got " + show(value));
      walk_unknown(c, *value.as_table(), path);
    } else if (key) {
      if (value.is_table()) c.fail(path, "expected " + kTypeNames.at(key->type) + ", got a table");
    } else {
      std::vector<std::string> ks, ts;
      for (auto* k : known_keys) ks.push_back(k->leaf());
      for (auto& [rel, t] : known_tables) ts.push_back("[" + rel + "]");
      std::sort(ks.begin(), ks.end());
      std::sort(ts.begin(), ts.end());
      for (auto& t : ts) ks.push_back(t);
      c.fail(path, std::string("unknown ") + (value.is_table() ? "table" : "key") +
                       " (known here: " + join(ks, ", ") + ")");
    }
  }
}

// _resolve / _applies: a key's effective value for `when` conditions (None when unset).
const toml::node* resolve(const Schema& s, const toml::table& raw, const std::string& path,
                          std::vector<std::string> seen);

bool applies(const Schema& s, const toml::table& raw, const Key& key, std::vector<std::string> seen) {
  if (!key.when_key) return true;
  for (auto& p : seen)
    if (p == key.path) return true;
  seen.push_back(key.path);
  auto cond = resolve(s, raw, *key.when_key, seen);
  if (!cond) return false;
  if (!key.when_in.empty()) {
    for (auto* x : key.when_in)
      if (same_value(*cond, *x)) return true;
    return false;
  }
  return same_value(*cond, *key.when_equals);
}

const toml::node* resolve(const Schema& s, const toml::table& raw, const std::string& path,
                          std::vector<std::string> seen) {
  const Key& key = *s.key(path);
  const toml::node* v = lookup(raw, path);
  const Table& table = *s.table(key.table());
  if (!table_present(raw, key.table()) && !table.defaults_when_absent) return nullptr;
  if (key.when_key && !applies(s, raw, key, seen)) return nullptr;
  if (v) return v;
  return key.default_value;
}

// The scene's name is one safe file-name component; the history has a bounded size
// (comparison/scene.py _check_limits).
using Values = std::map<std::string, const toml::node*>;

void check_limits(const Values& values, const Schema& s, const Ctx& c) {
  auto n = values.find("name");
  if (n != values.end() && n->second->is_string()) {
    const std::string& name = n->second->as_string()->get();
    bool ok = !name.empty() && name[0] != '.' &&
              static_cast<long long>(name.size()) <= s.name_max_length &&
              name.find_first_not_of(s.name_characters) == std::string::npos;
    if (!ok)
      c.fail("name", "expected at most " + std::to_string(s.name_max_length) +
                         " letters, digits, \".\", \"_\" or \"-\", not starting with \".\", got " +
                         show(*n->second));
  }
  auto st = values.find("snapshot_times");
  if (st != values.end() && st->second->is_array()) {
    const auto& a = items(*st->second);
    auto stem = [](double t) {
      char b[64];
      std::snprintf(b, sizeof b, "%.6f", t);
      return std::string(b);
    };
    for (size_t i = 1; i < a.size(); ++i)
      if (stem(as_double(a[i])) == stem(as_double(a[i - 1])))
        c.fail("snapshot_times", "item " + std::to_string(i) +
                                     ": expected a time whose file name (%.6f) differs from item " +
                                     std::to_string(i - 1) + "'s, got " + show(a[i]) + " (both " +
                                     stem(as_double(a[i])) + ")");
  }
  auto d = values.find("duration"), si = values.find("snapshot_interval");
  if (d != values.end() && si != values.end()) {
    const double q = as_double(*d->second) / as_double(*si->second);
    const double have = st != values.end() && st->second->is_array()
                            ? static_cast<double>(items(*st->second).size()) : 0.0;
    const double n = have + (q < 1e300 ? std::floor(q + 1e-9) + 1.0 : HUGE_VAL);
    if (n > static_cast<double>(s.max_snapshots))
      c.fail("snapshot_interval", "expected at most " + std::to_string(s.max_snapshots) +
                                      " snapshots (len(snapshot_times) + floor(duration/snapshot_interval) + 1), got " +
                                      show(toml::value<double>(n)));
  }
  auto iv = values.find("output_interval");
  if (d != values.end() && iv != values.end()) {
    const double q = as_double(*d->second) / as_double(*iv->second);
    const double rows = q < 1e300 ? std::floor(q + 1e-9) + 1.0 : HUGE_VAL;
    if (rows > static_cast<double>(s.max_history_rows))
      c.fail("output_interval", "expected at most " + std::to_string(s.max_history_rows) +
                                    " history rows (floor(duration/output_interval) + 1), got " +
                                    show(toml::value<double>(rows)));
  }
}

}  // namespace

std::pair<std::string, toml::table> parse_override(const std::string& item) {
  auto strip = [](const std::string& s) {
    const char* ws = " \t\n\r\f\v";
    auto b = s.find_first_not_of(ws);
    if (b == std::string::npos) return std::string();
    return s.substr(b, s.find_last_not_of(ws) - b + 1);
  };
  auto eq = item.find('=');
  std::string path = strip(item.substr(0, eq));
  bool bad = eq == std::string::npos || path.empty();
  for (auto& p : split_path(path)) bad = bad || p.empty();
  if (bad) throw SceneError("--set", std::nullopt, "expected key.path=value, got \"" + item + "\"");
  std::string text = strip(item.substr(eq + 1));
  toml::table v;
  try {
    v = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
  }
  if (!v.get("v")) v = toml::table{{"v", text}};  // bare words: control=pressure
  return {path, std::move(v)};
}

void validate_raw(const toml::table& raw, const std::string& file, const Origins& origins,
                  Scene& out) {
  const Schema& s = schema();
  Ctx c{s, file, origins};

  walk_unknown(c, raw, "");

  std::set<std::string> present;
  for (auto& t : s.tables)
    if (table_present(raw, t.path)) present.insert(t.path);
  for (auto& t : s.tables)
    if (t.required && !present.count(t.path))
      throw SceneError(file, std::nullopt, "[" + t.path + "]: missing table (required: " + t.doc + ")");

  for (auto& key : s.keys)
    if (const toml::node* v = lookup(raw, key.path)) {
      check_type(c, key, *v);
      check_bounds(c, key, *v);
    }

  Values values;
  std::vector<std::string> warnings;
  for (auto& key : s.keys) {
    const toml::node* v = lookup(raw, key.path);
    bool table_on = present.count(key.table()) || s.table(key.table())->defaults_when_absent;
    if (!table_on) continue;
    if (key.when_key && !applies(s, raw, key, {})) {
      if (v)
        warnings.push_back(SceneError::format(file, key.path, "") + "ignored: applies only when " +
                           key.when_text());
      continue;
    }
    if (v) {
      values[key.path] = v;
    } else if (key.default_value) {
      values[key.path] = key.default_value;
    } else if (key.required && present.count(key.table()) && !in_one_of(*s.table(key.table()), key.leaf())) {
      std::string unit = key.unit.empty() ? "" : ", " + key.unit;
      c.fail(key.path, "missing (required" + unit + ": " + key.doc + ")");
    }
  }

  for (auto& t : s.tables) {
    if (!present.count(t.path)) continue;
    const toml::table& node = t.path.empty() ? raw : *lookup(raw, t.path)->as_table();
    if (!t.one_of.empty()) {
      std::vector<const std::vector<std::string>*> given;
      std::vector<std::string> groups;
      for (auto& g : t.one_of) {
        bool any = false;
        for (auto& k : g) any = any || node.get(k);
        if (any) given.push_back(&g);
        groups.push_back("(" + join(g, ", ") + ")");
      }
      if (given.size() != 1)
        throw SceneError(file, std::nullopt,
                         "[" + t.path + "]: expected exactly one of " + join(groups, " or "));
      std::vector<std::string> have, missing;
      for (auto& k : *given[0]) (node.get(k) ? have : missing).push_back(k);
      if (!missing.empty())
        c.fail(t.path + "." + missing[0], "missing (given with " + join(have, ", ") + ")");
    }
    std::vector<std::pair<std::string, size_t>> lengths;
    for (auto& k : t.same_length)
      if (const toml::node* v = node.get(k)) lengths.emplace_back(k, items(*v).size());
    std::set<size_t> distinct;
    for (auto& l : lengths) distinct.insert(l.second);
    if (distinct.size() > 1) {
      const std::string& first = t.same_length[0];
      size_t n0 = 0;
      for (auto& l : lengths)
        if (l.first == first) n0 = l.second;
      for (auto& l : lengths)
        if (l.second != n0)
          c.fail(t.path + "." + l.first, "expected " + std::to_string(n0) + " numbers like " +
                                             first + ", got " + std::to_string(l.second));
    }
  }

  check_limits(values, s, c);
  for (auto& key : s.keys) {
    auto it = values.find(key.path);
    if (it == values.end()) continue;
    const toml::node& v = *it->second;
    if (const toml::node* mk = key.check("max_key")) {
      const std::string other = mk->value_or(std::string());
      auto b = values.find(other);
      if (b != values.end() && compare_numbers(v, *b->second) > 0)
        c.fail(key.path, "expected a number <= " + other + " (" + show(*b->second) + "), got " +
                             show(v));
    }
    if (const toml::node* mk = key.check("each_max_key")) {
      const std::string other = mk->value_or(std::string());
      auto b = values.find(other);
      if (b != values.end())
        for (size_t k = 0; k < items(v).size(); ++k)
          if (compare_numbers(items(v)[k], *b->second) > 0)
            c.fail(key.path, "item " + std::to_string(k) + ": expected a number <= " + other +
                                 " (" + show(*b->second) + "), got " + show(items(v)[k]));
    }
  }
  out.values = std::move(values);
  out.present_tables = std::move(present);
  out.warnings = std::move(warnings);
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(std::strerror(errno));
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw std::runtime_error(std::strerror(errno));
  return ss.str();
}

static bool is_file(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// Position of the first byte that is not valid UTF-8 (as Python's decoder sees it), or npos.
size_t utf8_error(const std::string& s) {
  size_t k = 0;
  while (k < s.size()) {
    unsigned char c = s[k];
    int n = c < 0x80 ? 0 : (c >= 0xc2 && c < 0xe0) ? 1 : (c >= 0xe0 && c < 0xf0) ? 2
          : (c >= 0xf0 && c < 0xf5) ? 3 : -1;
    if (n < 0) return k;
    for (int m = 1; m <= n; ++m)
      if (k + m >= s.size() || (static_cast<unsigned char>(s[k + m]) >> 6) != 2) return k;
    k += n + 1;
  }
  return std::string::npos;
}

// grains.file: a .csv, relative to the scene without ".." segments, or absolute
// (comparison/scene.py _grains_path).
static std::string grains_path(const std::string& scene, const std::string& text,
                               const std::string& file, const std::optional<std::string>& origin) {
  auto fail = [&](const std::string& m) { throw SceneError(file, std::string("grains.file"), m, origin); };
  if (text.size() < 4 || text.compare(text.size() - 4, 4, ".csv") != 0)
    fail("expected a path ending in .csv, got " + show(toml::value<std::string>(text)));
  if (text[0] != '/') {
    size_t k = 0;
    while (k <= text.size()) {
      size_t e = text.find('/', k);
      if (e == std::string::npos) e = text.size();
      if (text.compare(k, e - k, "..") == 0 && e - k == 2)
        fail("expected a path inside the scene's folder (no \"..\") or an absolute one, got " +
             show(toml::value<std::string>(text)));
      k = e + 1;
    }
  }
  // Relative to the scene's folder (std::filesystem: "a/./b" -> "a/b").
  return (std::filesystem::path(scene).parent_path() / text).lexically_normal().string();
}

std::vector<double> Scene::numbers(const std::string& key) const {
  std::vector<double> out;
  for (auto& e : items(at(key))) out.push_back(as_double(e));
  return out;
}

Scene load_scene(const std::string& path_arg, const std::vector<std::string>& sets) {
  Scene sc;
  sc.path = std::filesystem::path(path_arg).lexically_normal().string();
  const std::string& file = sc.path;
  std::string data;
  {
    struct stat st;
    if (::stat(path_arg.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
      throw SceneError(file, std::nullopt, "cannot read scene file (Is a directory)");
    if (::stat(path_arg.c_str(), &st) == 0 && !S_ISREG(st.st_mode))  // a FIFO, /dev/zero
      throw SceneError(file, std::nullopt, "cannot read scene file (not a regular file)");
    std::ifstream f(path_arg, std::ios::binary);
    if (!f) throw SceneError(file, std::nullopt, std::string("cannot read scene file (") +
                                                     std::strerror(errno) + ")");
    std::ostringstream ss;
    ss << f.rdbuf();
    data = ss.str();
  }
  auto doc = std::make_shared<toml::table>();
  try {
    *doc = toml::parse(data);
  } catch (const toml::parse_error& e) {
    auto& b = e.source().begin;
    throw SceneError(file, std::nullopt, "invalid TOML: " + std::string(e.description()) +
                                             " (at line " + std::to_string(b.line) + ", column " +
                                             std::to_string(b.column) + ")");
  }
  toml::table& raw = *doc;

  // overrides.apply: --set items in order, creating tables as needed.
  Origins origins;
  for (auto& item : sets) {
    auto [path, value] = parse_override(item);
    auto parts = split_path(path);
    toml::table* node = &raw;
    for (size_t k = 0; k + 1 < parts.size(); ++k) {
      toml::node* next = node->get(parts[k]);
      if (!next) next = &put(*node, parts[k], toml::table());
      if (!next->is_table()) {
        std::vector<std::string> head(parts.begin(), parts.begin() + k + 1);
        throw SceneError(file, join(head, "."), "is not a table", item);
      }
      node = next->as_table();
    }
    put(*node, parts.back(), *value.get("v"));
    origins[path] = item;
  }
  sc.overrides = sets;
  sc.doc = doc;
  validate_raw(raw, file, origins, sc);

  const Schema& s = schema();
  std::string where = file;
  GrainsCsv g;
  bool inline_grains = true;
  if (sc.has("grains.file")) {
    auto o = origins.find("grains.file");
    const std::string gf = grains_path(path_arg, sc.str("grains.file"), file,
        o == origins.end() ? std::optional<std::string>() : o->second);
    if (!is_file(gf))
      throw SceneError(file, std::string("grains.file"), "no such file \"" + gf + "\"",
                       o == origins.end() ? std::optional<std::string>() : o->second);
    g = read_grains_csv(gf);
    sc.grains_file = gf;
    sc.grains_sha256 = sha256_hex(read_file(gf));
    where = gf;
    inline_grains = false;
  } else {
    g.x = sc.numbers("grains.x");
    g.y = sc.numbers("grains.y");
    g.radius = sc.numbers("grains.radius");
  }
  if (sc.has("piston.gap") && !g.radius.empty()) {
    // The piston starts `gap` above the packing's top: its y0, as if given.
    double top = g.y[0] + g.radius[0];
    for (std::size_t k = 1; k < g.radius.size(); ++k) top = std::max(top, g.y[k] + g.radius[k]);
    toml::table& piston = *raw.get_as<toml::table>("piston");
    sc.values["piston.y0"] = &put(piston, "y0", toml::value<double>(top + sc.num("piston.gap")));
  }
  check_geometry(g, sc, s.overlap_tolerance, s.wall_tolerance, where, inline_grains);
  sc.x = std::move(g.x);
  sc.y = std::move(g.y);
  sc.radius = std::move(g.radius);
  sc.sha256 = sha256_hex(data);
  return sc;
}

}  // namespace dem2d
