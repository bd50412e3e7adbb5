// A disc on the floor under tilted gravity: rolls at (2/3) g sin(theta) when
// tan(theta) < 3 mu, slides at g (sin - mu cos) with angular acceleration 2 mu g cos / r.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"

using namespace dem2d;
using namespace dem2d_test;

namespace {
struct Motion {
  double t, vx, omega;
};
Motion run(const std::string& scene, int steps) {
  Scene sc = load_scene(scene, {"engine.reference.tolerance=1e-12",
                                "engine.reference.max_iterations=100000"});
  Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
  StepRecord rec;
  for (int k = 0; k < steps; ++k) EXPECT_TRUE(sim.advance(rec));
  return {sim.time(), sim.world().body[0].vx, sim.world().body[0].w};
}
const double g = 9.81, mu = 0.2, r = 0.005;
}  // namespace

TEST(Tilted, RollsWithoutSlipping) {
  const double th = 20.0 * M_PI / 180.0;
  ASSERT_LT(std::tan(th), 3 * mu);
  Motion m = run("scenes/verification/tilted_roll.toml", 2000);
  const double a = 2.0 / 3.0 * g * std::sin(th);
  EXPECT_LE(rel(m.vx / m.t, a), 1e-9);
  EXPECT_LE(rel(-m.omega * r, m.vx), 1e-9);  // rolling: v = -omega r (omega clockwise)
}

TEST(Tilted, SlidesWithFriction) {
  const double th = 40.0 * M_PI / 180.0;
  ASSERT_GT(std::tan(th), 3 * mu);
  Motion m = run("scenes/verification/tilted_slide.toml", 2000);
  EXPECT_LE(rel(m.vx / m.t, g * (std::sin(th) - mu * std::cos(th))), 1e-9);
  EXPECT_LE(rel(-m.omega / m.t, 2 * mu * g * std::cos(th) / r), 1e-9);
  EXPECT_GT(m.vx + m.omega * r, 0.0);  // the contact point slips forward
}
