// What the validator needs on toml++ nodes (Debian libtomlplusplus-dev) beyond toml++
// itself: a value as messages print it, numeric equality and order across integers and
// floats (1 == 1.0, as the schema's bounds mean it).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include <toml++/toml.h>

namespace dem2d {

// "fast", 3, 2.0, true as TOML spells them; "an array", "a table" for containers.
std::string show(const toml::node& v);
bool is_number(const toml::node& v);  // integer or float (a boolean is not)
double as_double(const toml::node& v);
// Equal values: numbers by value (integers exactly), strings, booleans, arrays item by item.
bool same_value(const toml::node& a, const toml::node& b);
// -1, 0, 1 as a < b, a == b, a > b, for two numbers.
int compare_numbers(const toml::node& a, const toml::node& b);
// Inserts a copy of `v` under `key` (replacing what was there) and returns it.
toml::node& put(toml::table& t, const std::string& key, const toml::node& v);

}  // namespace dem2d
