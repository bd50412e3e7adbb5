// The stress the criterion reads and the forces history.csv reports: means over a
// physical window tau (fragmentation.stress_window) of each step's values,
//   sigma_p(t) = (1 / tau) sum_{steps in (t - tau, t]} h sigma_p,step,
// i.e. eq. (4) with the contact impulses accumulated over the window for the forces.
// A rigid impact transmits a finite impulse in one step: its force impulse/h grows
// without bound as h -> 0, the window mean does not (impulse / tau), so the first
// breakage converges in h. The window holds K = max(1, round(tau / h)) steps (K = 1 is
// the stress of the step) and always divides by K: the steps before t = 0, and those
// before a fragment was born (its parent carried the load), count as zero. (Dividing by
// the steps run so far would make the first step's impact impulse/h again.)
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "stress.hpp"
#include "world.hpp"

namespace dem2d {

class StressWindow {
 public:
  static int steps_for(double tau, double h);
  explicit StressWindow(int steps = 1) : k_(steps < 1 ? 1 : steps) {}
  int steps() const { return k_; }
  // This step's V_p sigma_p per grain (ids increasing, as World) and normal wall forces.
  void push(const std::vector<std::int64_t>& ids, const std::vector<Tensor2>& sums,
            const std::array<double, kWalls>& wall_force);
  // Means over the window, indexed like the ids of the last push / follow.
  const std::vector<Tensor2>& mean_sums() const { return mean_; }
  double mean_wall_force(int k) const { return wall_mean_[k]; }
  // After fragmentation: rows follow the grains by id; a new id starts with zeros.
  void follow(const std::vector<std::int64_t>& ids);

 private:
  void update_means();
  int k_;
  long pushes_ = 0;
  std::vector<std::int64_t> ids_;
  std::vector<Tensor2> ring_, sum_, mean_;  // ring: K slots of n rows
  std::vector<std::array<double, kWalls>> wall_ring_;
  std::array<double, kWalls> wall_sum_{}, wall_mean_{};
};

}  // namespace dem2d
