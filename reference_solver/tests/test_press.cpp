// The press drive: a crosshead at speed v pulls a spring k on a piston of mass M
// (stepper.cpp, implicit theta-scheme). A free piston, starting at rest, oscillates about
// the crosshead with amplitude v/w; on a rigid disc
// standing on the floor the piston stops and the force grows as k v t.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"

using namespace dem2d;
using namespace dem2d_test;

namespace {
const char* kPress = R"(name = "press"
thickness = 0.01
gravity = [0.0, -9.81]
duration = 0.005
output_interval = 0.0001
[material]
density = 1000.0
friction = 0.2
[box]
width = 0.02
[piston]
gap = 0.0
control = "press"
velocity = 0.5
stiffness = 1.0e6
mass = 0.01
[grains]
x = [0.01]
y = [0.005]
radius = [0.005]
)";
}  // namespace

TEST(Press, FreePistonOscillatesAboutTheCrosshead) {
  // The piston starts at rest and the crosshead at -v: z = y - y_c obeys z'' = -w^2 z,
  // z(0) = 0, z'(0) = v, so z = (v/w) sin(w t), w = sqrt(k/M); the theta = 1/2 scheme
  // keeps the amplitude (it conserves the oscillator's energy).
  Scene sc = scene_from_text(kPress, {"piston.gap=0.01"});
  Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
  StepRecord rec;
  const double v = 0.5, w0 = std::sqrt(1.0e6 / 0.01), amp = v / w0;
  EXPECT_EQ(sim.world().wall(kPiston).vy, 0.0);
  double zmax = 0;
  for (int k = 0; k < 1000; ++k) {  // 10 ms, 5 mm < gap
    ASSERT_TRUE(sim.advance(rec));
    const World& w = sim.world();
    zmax = std::max(zmax, std::abs(w.piston_y - w.crosshead_y(sim.time())));
    EXPECT_EQ(rec.piston_force, 0.0);
  }
  EXPECT_LE(zmax, amp * (1 + 1e-6));
  EXPECT_GE(zmax, amp * 0.99);
}

TEST(Press, RigidDiscLoadsTheSpring) {
  Scene sc = scene_from_text(kPress, {"engine.reference.tolerance=1e-10",
                                      "engine.reference.max_iterations=10000",
                                      "stress_window=0"});
  Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
  StepRecord rec;
  const double k = 1e6, v = 0.5, h = 1e-5;
  ASSERT_TRUE(sim.advance(rec));
  // The piston starts at rest on the disc: it never moves.
  const double y_stop = sim.world().piston_y;
  EXPECT_NEAR(y_stop, 0.01, 1e-12);
  for (int s = 2; s <= 500; ++s) {
    ASSERT_TRUE(sim.advance(rec));
    EXPECT_TRUE(rec.info.solve.converged) << s;
  }
  const World& w = sim.world();
  const double t = sim.time();
  EXPECT_NEAR(w.piston_y, y_stop, 1e-12);
  EXPECT_NEAR(w.wall(kPiston).vy, 0.0, 1e-12);
  // theta = 1/2: the contact force of a step is the spring force at mid-step,
  // k (y_c(t - h/2) - y_stop), carried by the disc down to the floor with its weight.
  const double spring = k * (w.crosshead_y0 - v * (t - h / 2) - y_stop);
  EXPECT_NEAR(rec.piston_force, -spring, 1e-9 * k * v * t);
  EXPECT_NEAR(rec.floor_force, rec.piston_force + 1000 * M_PI * 25e-6 * 0.01 * 9.81,
              1e-9 * rec.piston_force);
}
