// Numbers as text, through std::to_chars / std::from_chars: Python's repr(float) spelling
// for output files and messages (the run output format v1 shares it with the YADE side),
// printf's %.Ng, and the grains CSV's decimal cells.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

namespace dem2d {

std::string py_repr(double v);          // repr(float): '0.0001', '1e-05', '400.0', 'nan', 'inf'
std::string py_repr(std::int64_t v);    // repr(int)
std::string fmt_g(double v, int digits);  // printf %.Ng
// A decimal number, [+-]digits[.digits][(e|E)[+-]digits] or [+-].digits[...]: the grains
// CSV's cells (comparison/grain_checks.py DECIMAL). False for anything else.
bool parse_decimal(std::string_view text, double& out);

}  // namespace dem2d
