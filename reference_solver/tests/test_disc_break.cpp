// A single disc under a pressure-ramped piston breaks when the piston force reaches
// sigma_c pi r T / 2 (diametral loading: mean stress uniaxial, sigma_yy = -2F/(pi r T)),
// into the 12 Apollonian fragments: tangent, inside the parent's circle, area fraction
// 0.866391, the a/2 pair side by side across the load (split along the load).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "helpers.hpp"

using namespace dem2d;
using namespace dem2d_test;

TEST(DiscBreak, BreaksAtDiametralStrength) {
  Scene sc = load_scene("scenes/verification/disc_break.toml", {"engine.reference.tolerance=1e-10",
                                                                 "engine.reference.max_iterations=100000"});
  Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
  const double a = 0.005, T = 0.01, sc_ = 5e6, F = sc_ * M_PI * a * T / 2;  // 392.699 N
  const double step_increment = 1.9634954084936208e8 * 0.02 * T * 1e-5;     // N per step
  StepRecord rec;
  double previous_force = 0;
  std::vector<Breakage> br;
  World before;
  for (int k = 0; k < 1200 && br.empty(); ++k) {
    previous_force = rec.piston_force;
    before = sim.world();
    ASSERT_TRUE(sim.advance(rec));
    br = rec.breakages;
  }
  ASSERT_EQ(br.size(), 1u);
  // Breaks at the first step where the piston force reaches F (the disc's weight adds
  // m g / 2 = 0.004 N to the mean of the two contact forces: tolerance 2e-5 F).
  EXPECT_LT(previous_force, F * (1 - 2e-5));
  EXPECT_GE(rec.piston_force, F * (1 - 2e-5));
  EXPECT_LE(rec.piston_force, F + 2 * step_increment);
  EXPECT_LE(rel(br[0].s2, -2 * rec.piston_force / (M_PI * a * T)), 1e-3);

  const World& w = sim.world();
  ASSERT_EQ(w.n(), 12u);
  const double cx = before.x[0], cy = before.y[0];
  double area = 0;
  for (size_t k = 0; k < 12; ++k) {
    EXPECT_EQ(w.id[k], static_cast<long>(k) + 1);
    EXPECT_EQ(w.parent[k], 0);
    EXPECT_EQ(w.generation[k], 1);
    area += w.r[k] * w.r[k] / (a * a);
    // Inside the parent's circle and tangent to it.
    const double d = std::hypot(w.x[k] - cx, w.y[k] - cy);
    EXPECT_NEAR(d + w.r[k], a, 1e-12 * a) << "fragment " << k;
  }
  EXPECT_NEAR(area, 0.866391, 5e-7);
  int tangencies = 0;
  for (size_t i = 0; i < 12; ++i)
    for (size_t j = i + 1; j < 12; ++j) {
      const double gap = std::hypot(w.x[j] - w.x[i], w.y[j] - w.y[i]) - w.r[i] - w.r[j];
      EXPECT_GT(gap, -1e-12 * a) << i << "," << j;
      if (std::fabs(gap) <= 1e-12 * a) ++tangencies;
    }
  EXPECT_EQ(tangencies, 21);
  // The two a/2 fragments (the pattern's first two): side by side horizontally, across
  // the vertical load; the split between them is vertical, along the load.
  EXPECT_NEAR(w.r[0], a / 2, 1e-15);
  EXPECT_NEAR(w.r[1], a / 2, 1e-15);
  EXPECT_NEAR(w.y[0], w.y[1], 1e-12 * a);
  EXPECT_NEAR(std::fabs(w.x[0] - w.x[1]), a, 1e-12 * a);
  EXPECT_NEAR(br[0].angle, M_PI / 2, 1e-6);  // s2 (most compressive) is vertical
}
