// Uniform cell grid (the paper's partitioning of the domain): bins grain centres by a
// counting sort in O(p) and lists, for each grain, the grains of the 3x3 surrounding
// cells. Cells are at least as large as the largest interaction distance, so no pair
// is missed, and the work per grain is bounded when the packing density is.
#pragma once
#include <cstdint>
#include <vector>

namespace dem2d {

class CellGrid {
 public:
  // Builds the grid over the bounding box of the centres with cells of size >= cell.
  void build(const std::vector<double>& x, const std::vector<double>& y, double cell);
  // Calls f(j) for every grain j > i in the 3x3 cells around grain i; returns the count.
  template <class F>
  long for_neighbours(std::size_t i, F&& f) const {
    long tested = 0;
    long cx = cell_of_[i] % nx_, cy = cell_of_[i] / nx_;
    for (long ay = cy - 1; ay <= cy + 1; ++ay) {
      if (ay < 0 || ay >= ny_) continue;
      for (long ax = cx - 1; ax <= cx + 1; ++ax) {
        if (ax < 0 || ax >= nx_) continue;
        long c = ay * nx_ + ax;
        for (long q = start_[c]; q < start_[c + 1]; ++q) {
          std::size_t j = static_cast<std::size_t>(items_[q]);
          if (j <= i) continue;
          ++tested;
          f(j);
        }
      }
    }
    return tested;
  }
  long cells() const { return nx_ * ny_; }

 private:
  long nx_ = 1, ny_ = 1;
  std::vector<std::int32_t> cell_of_, start_, items_, fill_;
};

}  // namespace dem2d
