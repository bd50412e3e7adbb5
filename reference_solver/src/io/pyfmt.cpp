#include "pyfmt.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace dem2d {

// Shortest round-trip digits (to_chars), fixed for 1e-4 <= |v| < 1e16 and zero, else
// exponential, with ".0" on fixed integers: Python's float_repr_style 'short'.
std::string py_repr(double v) {
  if (std::isnan(v)) return "nan";  // to_chars writes "-nan" for a negative one
  char b[64];
  const double a = std::fabs(v);
  const bool fixed = a == 0 || (a >= 1e-4 && a < 1e16);
  std::string s(b, std::to_chars(b, b + sizeof b, v, fixed ? std::chars_format::fixed
                                                           : std::chars_format::scientific).ptr);
  if (fixed && std::isfinite(v) && s.find('.') == std::string::npos) s += ".0";
  return s;
}

std::string py_repr(std::int64_t v) { return std::to_string(v); }

std::string fmt_g(double v, int digits) {
  char b[64];
  return std::string(b, std::to_chars(b, b + sizeof b, v, std::chars_format::general, digits).ptr);
}

// The grammar checked by hand (from_chars would also take "inf", "nan" and hex-free
// forms Python's float refuses); strtod then rounds as float() does: 1e999 -> inf, 1e-400 -> 0.
bool parse_decimal(std::string_view s, double& out) {
  auto digits = [&](std::size_t k) {
    std::size_t n = 0;
    while (k + n < s.size() && s[k + n] >= '0' && s[k + n] <= '9') ++n;
    return n;
  };
  std::size_t k = !s.empty() && (s[0] == '+' || s[0] == '-');
  std::size_t n = digits(k);
  k += n;
  if (k < s.size() && s[k] == '.') {
    const std::size_t f = digits(k + 1);
    n += f;
    k += 1 + f;
  }
  if (n == 0) return false;
  if (k < s.size() && (s[k] == 'e' || s[k] == 'E')) {
    k += 1 + (k + 1 < s.size() && (s[k + 1] == '+' || s[k + 1] == '-'));
    const std::size_t x = digits(k);
    if (x == 0) return false;
    k += x;
  }
  if (k != s.size()) return false;
  out = std::strtod(std::string(s).c_str(), nullptr);
  return true;
}

}  // namespace dem2d
