// Anderson acceleration of the sweeps: the same answer as plain Gauss-Seidel in fewer
// sweeps, and never a false convergence on a problem without solution.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gauss_seidel.hpp"
#include "helpers.hpp"

using namespace dem2d;
using namespace dem2d_test;

namespace {
struct BreakRun {
  long sweeps = 0;
  int step = -1;
  double force = 0;
  std::size_t grains = 0;
};

// disc_break solved to 1e-10: the step it breaks at, the piston force then, the sweeps.
BreakRun disc_break(int memory) {
  Scene sc = load_scene("scenes/verification/disc_break.toml",
                        {"engine.reference.tolerance=1e-10", "engine.reference.max_iterations=100000",
                         "engine.reference.anderson_memory=" + std::to_string(memory)});
  Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
  BreakRun out;
  StepRecord rec;
  for (int k = 0; k < 1200; ++k) {
    EXPECT_TRUE(sim.advance(rec));
    EXPECT_TRUE(rec.info.solve.converged) << "step " << k;
    out.sweeps += rec.info.solve.iterations;
    if (!rec.breakages.empty() && out.step < 0) {
      out.step = k;
      out.force = rec.piston_force;
    }
  }
  out.grains = sim.world().n();
  return out;
}
}  // namespace

TEST(Anderson, SameBreakageInFewerSweeps) {
  const BreakRun gs = disc_break(0), aa = disc_break(3);
  ASSERT_GE(gs.step, 0);
  EXPECT_EQ(aa.step, gs.step);
  // Both converged to 1e-10: the forces agree far below the 2e-5 the criterion allows.
  EXPECT_LE(rel(aa.force, gs.force), 1e-7);
  EXPECT_EQ(aa.grains, gs.grains);
  // Measured: 144 400 sweeps plain, 11 940 accelerated.
  EXPECT_LT(aa.sweeps * 4, gs.sweeps);
}

// A grain pressed by a wall with a closing velocity of 0.5 m/s under an impulse so large
// that r - rho u^ rounds to r: the natural-map part of the residual reads zero, the
// closing-velocity part must not.
TEST(Anderson, ResidualSeesClosingVelocityUnderHugeImpulse) {
  std::vector<Contact> cs(1);
  Contact& c = cs[0];
  c.i = 0;
  c.j = 1;
  c.nx = 0;
  c.ny = 1;
  c.ri = c.rj = 0;
  c.gamma = 1;
  c.shift = 0;
  c.rn = 1e17;
  c.rt = 0;
  c.mu = 0.2;
  Body b[2] = {{0, 0.5, 0, 1, 1, 1}, {0, 0, 0, 0, 0, 0}};  // u_n = v_j - v_i = -0.5
  const double qn = -0.5, qt = 0;
  const double r = contact_residual(cs, b, 1.0, 0.5, &qn, &qt);
  EXPECT_GE(r, 0.99);
}
