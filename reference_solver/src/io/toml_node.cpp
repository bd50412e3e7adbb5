#include "toml_node.hpp"

#include "pyfmt.hpp"

namespace dem2d {

std::string show(const toml::node& v) {
  if (v.is_array()) return "an array";
  if (v.is_table()) return "a table";
  if (auto* s = v.as_string()) return "\"" + s->get() + "\"";
  if (auto* x = v.as_boolean()) return x->get() ? "true" : "false";
  if (auto* x = v.as_integer()) return std::to_string(x->get());
  if (auto* x = v.as_floating_point()) return py_repr(x->get());  // shortest round trip
  return v.is_date() ? "date" : v.is_time() ? "time" : "datetime";  // tomllib's type names
}

bool is_number(const toml::node& v) { return v.is_integer() || v.is_floating_point(); }

// An integer as the nearest double (toml++'s value<double>() refuses integers beyond 2^53).
double as_double(const toml::node& v) {
  if (auto* i = v.as_integer()) return static_cast<double>(i->get());
  if (auto* f = v.as_floating_point()) return f->get();
  return 0.0;
}

int compare_numbers(const toml::node& a, const toml::node& b) {
  if (a.is_integer() && b.is_integer()) {
    const auto x = a.as_integer()->get(), y = b.as_integer()->get();
    return x < y ? -1 : (x > y ? 1 : 0);
  }
  const double x = as_double(a), y = as_double(b);
  return x < y ? -1 : (x > y ? 1 : 0);
}

bool same_value(const toml::node& a, const toml::node& b) {
  if (is_number(a) && is_number(b)) return compare_numbers(a, b) == 0;
  if (a.type() != b.type()) return false;
  if (auto* s = a.as_string()) return s->get() == b.as_string()->get();
  if (auto* x = a.as_boolean()) return x->get() == b.as_boolean()->get();
  if (auto* x = a.as_array()) {
    const toml::array& y = *b.as_array();
    if (x->size() != y.size()) return false;
    for (std::size_t k = 0; k < x->size(); ++k)
      if (!same_value((*x)[k], y[k])) return false;
    return true;
  }
  return false;  // tables, dates, times: never a bound or a condition
}

toml::node& put(toml::table& t, const std::string& key, const toml::node& v) {
  v.visit([&](auto&& x) { t.insert_or_assign(key, x); });
  return *t.get(key);
}

}  // namespace dem2d
