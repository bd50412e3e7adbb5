#include "grid.hpp"

#include <algorithm>
#include <cmath>

namespace dem2d {

void CellGrid::build(const std::vector<double>& x, const std::vector<double>& y, double cell) {
  std::size_t n = x.size();
  cell_of_.resize(n);
  items_.resize(n);
  if (n == 0) {
    nx_ = ny_ = 1;
    start_.assign(2, 0);
    return;
  }
  double x0 = x[0], x1 = x[0], y0 = y[0], y1 = y[0];
  for (std::size_t k = 1; k < n; ++k) {
    x0 = std::min(x0, x[k]); x1 = std::max(x1, x[k]);
    y0 = std::min(y0, y[k]); y1 = std::max(y1, y[k]);
  }
  // At most about 2n cells (and never fewer than the interaction distance allows).
  double area_cell = std::max(cell * cell, (x1 - x0 + cell) * (y1 - y0 + cell) / (2.0 * n + 1));
  double cs = std::max(cell, std::sqrt(area_cell));
  // Along an axis more than 4n + 4 cells (a grain flown far away, coordinates near the
  // double range, NaN) would ask for billions of them: one cell there instead.
  const double most = 4.0 * static_cast<double>(n) + 4.0;
  auto along = [&](double extent) { return extent / cs < most ? static_cast<long>(extent / cs) + 1 : 1L; };
  auto bin = [&](double offset, long cells) {
    return offset / cs < static_cast<double>(cells - 1) ? static_cast<long>(offset / cs) : cells - 1;
  };
  nx_ = along(x1 - x0);
  ny_ = along(y1 - y0);
  start_.assign(nx_ * ny_ + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    long cx = bin(x[k] - x0, nx_);
    long cy = bin(y[k] - y0, ny_);
    cell_of_[k] = static_cast<std::int32_t>(cy * nx_ + cx);
    start_[cell_of_[k] + 1]++;
  }
  for (long c = 0; c < nx_ * ny_; ++c) start_[c + 1] += start_[c];
  fill_.assign(start_.begin(), start_.end() - 1);
  for (std::size_t k = 0; k < n; ++k) items_[fill_[cell_of_[k]]++] = static_cast<std::int32_t>(k);
}

}  // namespace dem2d
