// Discs at rest: contact forces equal the weight carried, and each grain's sigma_yy is
// the Love-Weber value -(F_below + F_above) r / (pi r^2 T) (eq. 4, no inertia at rest).
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"

using namespace dem2d;
using namespace dem2d_test;

namespace {
// Contact normal force (N) between ids i and j (j < 0: wall) after the last step.
double contact_force(const Simulation& sim, long i, long j) {
  for (auto& c : sim.contact_rows())
    if (c.i == i && c.j == j) return c.fn;
  return 0;
}

void run_steps(Simulation& sim, int n) {
  StepRecord rec;
  for (int k = 0; k < n; ++k) ASSERT_TRUE(sim.advance(rec));
}
}  // namespace

TEST(Statics, DiscAtRestOnFloor) {
  Scene sc = scene_from_text(kDiscScene, {"engine.reference.tolerance=1e-12"});
  Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
  run_steps(sim, 20);
  const double T = 0.01, r = 0.005, m = 1000.0 * M_PI * r * r * T, W = m * 9.81;
  EXPECT_LE(rel(contact_force(sim, 0, -1), W), 1e-8);
  EXPECT_LE(rel(sim.world().syy[0], -W * r / (M_PI * r * r * T)), 1e-8);
  EXPECT_LE(std::fabs(sim.world().sxx[0]), 1e-8 * W / (M_PI * r * T));
  EXPECT_LE(std::fabs(sim.world().sxy[0]), 1e-8 * W / (M_PI * r * T));
  EXPECT_LE(std::fabs(sim.world().body[0].vy), 1e-12);
}

TEST(Statics, ColumnOfThreeDiscs) {
  Scene sc = load_scene("scenes/verification/column.toml", {"engine.reference.tolerance=1e-12",
                                                             "engine.reference.max_iterations=100000"});
  Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
  run_steps(sim, 50);
  const double T = 0.01, g = 9.81;
  const double r[3] = {0.005, 0.004, 0.003};
  double w[3];
  for (int k = 0; k < 3; ++k) w[k] = 1000.0 * M_PI * r[k] * r[k] * T * g;
  const double f_floor = contact_force(sim, 0, -1), f01 = contact_force(sim, 0, 1),
               f12 = contact_force(sim, 1, 2);
  EXPECT_LE(rel(f_floor, w[0] + w[1] + w[2]), 1e-8);
  EXPECT_LE(rel(f01, w[1] + w[2]), 1e-8);
  EXPECT_LE(rel(f12, w[2]), 1e-8);
  const double carried[3][2] = {{w[0] + w[1] + w[2], w[1] + w[2]}, {w[1] + w[2], w[2]}, {w[2], 0}};
  for (int k = 0; k < 3; ++k) {
    const double expected = -(carried[k][0] + carried[k][1]) * r[k] / (M_PI * r[k] * r[k] * T);
    EXPECT_LE(rel(sim.world().syy[k], expected), 1e-8) << "grain " << k;
    EXPECT_LE(std::fabs(sim.world().sxx[k]), 1e-8 * std::fabs(expected)) << "grain " << k;
  }
}
