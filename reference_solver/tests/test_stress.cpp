// sigma_p of eq. (4) is symmetric to round-off even for a grain with angular acceleration:
// the rotational-inertia term cancels the torque of the contact forces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "helpers.hpp"

using namespace dem2d;
using namespace dem2d_test;

TEST(Stress, SymmetricUnderAngularAcceleration) {
  Scene sc = load_scene("scenes/verification/tilted_slide.toml", {"engine.reference.tolerance=1e-12"});
  Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
  StepRecord rec;
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(sim.advance(rec));
  const Tensor2& s = sim.moment_sums()[0];  // V sigma: xx, xy, yx, yy
  const double scale = std::max({std::fabs(s[0]), std::fabs(s[1]), std::fabs(s[2]), std::fabs(s[3])});
  // The contact torque alone (without the inertia term) is not small:
  const double alpha = 2 * 0.2 * 9.81 * std::cos(40 * M_PI / 180) / 0.005;
  const double inertia = sim.world().I[0];
  EXPECT_GT(inertia * alpha, 0.1 * scale);
  EXPECT_LE(std::fabs(s[1] - s[2]), 1e-12 * scale);
}

TEST(Stress, RotationalInertiaTermAlone) {
  // A free disc spun up by nothing: no contacts, constant omega -> centrifugal tension
  // omega^2 I / 2 / V on the diagonal, no shear.
  Scene sc = scene_from_text(R"(name = "spin"
thickness = 0.01
gravity = [0.0, 0.0]
duration = 0.001
stress_window = 0.0
output_interval = 0.001
[material]
density = 1000.0
friction = 0.2
[box]
width = 0.1
[grains]
x = [0.05]
y = [0.05]
radius = [0.005]
)");
  World w = world_from_scene(sc);
  w.body[0].w = 100.0;
  Simulation sim(std::move(w), parameters_from_scene(sc));
  StepRecord rec;
  ASSERT_TRUE(sim.advance(rec));
  const double r = 0.005, V = M_PI * r * r * 0.01, I = sim.world().I[0];
  EXPECT_LE(rel(sim.world().sxx[0], 100.0 * 100.0 * I / 2 / V), 1e-14);
  EXPECT_LE(rel(sim.world().syy[0], 100.0 * 100.0 * I / 2 / V), 1e-14);
  EXPECT_EQ(sim.world().sxy[0], 0.0);
}
