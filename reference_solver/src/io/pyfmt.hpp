// Number formatting as Python prints it, so messages and output files match the
// Python side byte for byte: repr(float) (shortest round-trip) and '%.3g'.
#pragma once
#include <cstdint>
#include <string>

namespace dem2d {

std::string py_repr(double v);          // repr(float): '0.0001', '1e-05', '400.0', 'nan', 'inf'
std::string py_repr(std::int64_t v);    // repr(int)
std::string fmt_g(double v, int digits);  // Python f"{v:.{digits}g}" (C printf %.Ng)
// Python float(text) for CSV cells (after strip): decimal, exponent, inf/infinity/nan,
// digit underscores. Returns false when Python would raise ValueError.
bool py_float(const std::string& text, double& out);

}  // namespace dem2d
