#include "stress_window.hpp"

#include <algorithm>
#include <cmath>

namespace dem2d {

int StressWindow::steps_for(double tau, double h) {
  return std::max(1, static_cast<int>(std::lround(tau / h)));
}

void StressWindow::push(const std::vector<std::int64_t>& ids, const std::vector<Tensor2>& sums,
                        const std::array<double, kWalls>& wall_force) {
  if (ids != ids_) follow(ids);  // first push (or grains changed without follow)
  const std::size_t n = ids_.size();
  const std::size_t slot = static_cast<std::size_t>(pushes_ % k_);
  if (ring_.size() != static_cast<std::size_t>(k_) * n) ring_.assign(k_ * n, Tensor2{0, 0, 0, 0});
  if (wall_ring_.size() != static_cast<std::size_t>(k_)) wall_ring_.assign(k_, {});
  Tensor2* row = ring_.data() + slot * n;
  for (std::size_t i = 0; i < n; ++i)
    for (int e = 0; e < 4; ++e) {
      sum_[i][e] += sums[i][e] - row[i][e];
      row[i][e] = sums[i][e];
    }
  for (int w = 0; w < kWalls; ++w) {
    wall_sum_[w] += wall_force[w] - wall_ring_[slot][w];
    wall_ring_[slot][w] = wall_force[w];
  }
  ++pushes_;
  // Running sums drift by round-off: summed afresh once per window (O(n) a step on
  // average), which also makes K = 1 exactly the step's own values.
  if (pushes_ % k_ == 0) {
    std::fill(sum_.begin(), sum_.end(), Tensor2{0, 0, 0, 0});
    wall_sum_.fill(0);
    for (int s = 0; s < k_; ++s) {
      const Tensor2* r = ring_.data() + static_cast<std::size_t>(s) * n;
      for (std::size_t i = 0; i < n; ++i)
        for (int e = 0; e < 4; ++e) sum_[i][e] += r[i][e];
      for (int w = 0; w < kWalls; ++w) wall_sum_[w] += wall_ring_[s][w];
    }
  }
  update_means();
}

void StressWindow::update_means() {
  const double inv = 1.0 / static_cast<double>(k_);
  mean_.resize(sum_.size());
  for (std::size_t i = 0; i < sum_.size(); ++i)
    for (int e = 0; e < 4; ++e) mean_[i][e] = sum_[i][e] * inv;
  for (int w = 0; w < kWalls; ++w) wall_mean_[w] = wall_sum_[w] * inv;
}

void StressWindow::follow(const std::vector<std::int64_t>& ids) {
  const std::size_t n0 = ids_.size(), n = ids.size();
  // Both id lists increase: one merge pass maps each new row to its old one (or none).
  std::vector<long> from(n, -1);
  for (std::size_t a = 0, b = 0; a < n; ++a) {
    while (b < n0 && ids_[b] < ids[a]) ++b;
    if (b < n0 && ids_[b] == ids[a]) from[a] = static_cast<long>(b);
  }
  std::vector<Tensor2> ring(static_cast<std::size_t>(k_) * n, Tensor2{0, 0, 0, 0});
  std::vector<Tensor2> sum(n, Tensor2{0, 0, 0, 0});
  const bool had = ring_.size() == static_cast<std::size_t>(k_) * n0;
  for (std::size_t a = 0; a < n; ++a) {
    if (from[a] < 0) continue;
    sum[a] = sum_[from[a]];
    if (had)
      for (int s = 0; s < k_; ++s) ring[s * n + a] = ring_[s * n0 + from[a]];
  }
  ids_ = ids;
  ring_.swap(ring);
  sum_.swap(sum);
  update_means();
}

}  // namespace dem2d
