#include "pyfmt.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace dem2d {

std::string py_repr(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // Shortest round-trip digits in scientific form: [-]d[.ddd]e[+-]XX.
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  std::string s(buf, res.ptr);
  bool neg = s[0] == '-';
  if (neg) s.erase(0, 1);
  auto epos = s.find('e');
  std::string mant = s.substr(0, epos);
  int exp10 = std::atoi(s.c_str() + epos + 1);
  std::string digits;
  for (char c : mant)
    if (c != '.') digits += c;
  std::string out = neg ? "-" : "";
  // Python's repr: fixed notation when -4 <= exponent < 16, else exponential.
  if (exp10 >= -4 && exp10 < 16) {
    int point = exp10 + 1;  // digits before the decimal point
    if (point <= 0) {
      out += "0." + std::string(-point, '0') + digits;
    } else if (point >= static_cast<int>(digits.size())) {
      out += digits + std::string(point - digits.size(), '0') + ".0";
    } else {
      out += digits.substr(0, point) + "." + digits.substr(point);
    }
  } else {
    out += digits.substr(0, 1);
    if (digits.size() > 1) out += "." + digits.substr(1);
    char e[16];
    std::snprintf(e, sizeof e, "e%c%02d", exp10 < 0 ? '-' : '+', std::abs(exp10));
    out += e;
  }
  return out;
}

std::string py_repr(std::int64_t v) { return std::to_string(v); }

std::string fmt_g(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

bool py_float(const std::string& text, double& out) {
  std::string s;
  // Underscores are allowed only between digits (PEP 515).
  for (size_t k = 0; k < text.size(); ++k) {
    char c = text[k];
    if (c == '_') {
      if (k == 0 || k + 1 == text.size() || !std::isdigit((unsigned char)text[k - 1]) ||
          !std::isdigit((unsigned char)text[k + 1]))
        return false;
      continue;
    }
    s += c;
  }
  if (s.empty()) return false;
  size_t k = 0;
  bool neg = false;
  if (s[k] == '+' || s[k] == '-') neg = s[k++] == '-';
  std::string rest = s.substr(k);
  std::string low;
  for (char c : rest) low += static_cast<char>(std::tolower((unsigned char)c));
  if (low == "inf" || low == "infinity") {
    out = neg ? -INFINITY : INFINITY;
    return true;
  }
  if (low == "nan") {
    out = NAN;
    return true;
  }
  // [digits][.digits][e[+-]digits] with at least one mantissa digit.
  size_t p = 0, nd = 0;
  while (p < rest.size() && std::isdigit((unsigned char)rest[p])) ++p, ++nd;
  if (p < rest.size() && rest[p] == '.') {
    ++p;
    while (p < rest.size() && std::isdigit((unsigned char)rest[p])) ++p, ++nd;
  }
  if (nd == 0) return false;
  if (p < rest.size() && (rest[p] == 'e' || rest[p] == 'E')) {
    ++p;
    if (p < rest.size() && (rest[p] == '+' || rest[p] == '-')) ++p;
    size_t ne = 0;
    while (p < rest.size() && std::isdigit((unsigned char)rest[p])) ++p, ++ne;
    if (ne == 0) return false;
  }
  if (p != rest.size()) return false;
  out = std::strtod(s.c_str(), nullptr);
  return true;
}

}  // namespace dem2d
