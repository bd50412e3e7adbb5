// The local law: projection on the Coulomb cone in each regime, and the bipotential
// predictor-corrector converging to the Signorini-Coulomb solution of a local problem.
#include <gtest/gtest.h>

#include <cmath>

#include "bipotential.hpp"

using namespace dem2d;

TEST(Projection, SeparationInPolarCone) {
  double rn, rt;
  EXPECT_EQ(project_cone(-1.0, 0.1, 0.5, rn, rt), Regime::Separation);
  EXPECT_EQ(rn, 0.0);
  EXPECT_EQ(rt, 0.0);
  // Boundary of the polar cone: mu |t| = -n.
  EXPECT_EQ(project_cone(-0.5, 1.0, 0.5, rn, rt), Regime::Separation);
}

TEST(Projection, StickInsideCone) {
  double rn, rt;
  EXPECT_EQ(project_cone(2.0, -0.3, 0.2, rn, rt), Regime::Stick);
  EXPECT_EQ(rn, 2.0);
  EXPECT_EQ(rt, -0.3);
}

TEST(Projection, SlipOntoConeBoundary) {
  double rn, rt;
  const double mu = 0.2, tn = 1.0, tt = 3.0;
  EXPECT_EQ(project_cone(tn, tt, mu, rn, rt), Regime::Slip);
  // Analytic projection: rn = (tn + mu |tt|) / (1 + mu^2), rt = mu rn sign(tt).
  EXPECT_NEAR(rn, (tn + mu * tt) / (1 + mu * mu), 1e-15);
  EXPECT_NEAR(rt, mu * rn, 1e-15);
  // The projection is orthogonal: tau - r is normal to the cone boundary (t - mu n).
  const double dn = tn - rn, dt = tt - rt;
  EXPECT_NEAR(dn * rn + dt * rt, 0.0, 1e-14);  // (tau - r) . r = 0 on the cone surface
  // Negative tangential side.
  EXPECT_EQ(project_cone(tn, -tt, mu, rn, rt), Regime::Slip);
  EXPECT_NEAR(rt, -mu * rn, 1e-15);
}

TEST(Projection, FrictionlessCone) {
  double rn, rt;
  EXPECT_EQ(project_cone(1.0, 2.0, 0.0, rn, rt), Regime::Slip);
  EXPECT_EQ(rn, 1.0);
  EXPECT_EQ(rt, 0.0);
  EXPECT_EQ(project_cone(-1.0, 2.0, 0.0, rn, rt), Regime::Separation);
}

// Local problem u = W r + q with W = diag(wn, 3 wn) (a disc on a wall): iterate the
// bipotential step and compare with the analytic solution of each regime.
static void solve_local(double wn, double qn, double qt, double mu, double gamma_rel, int its,
                        double& rn, double& rt) {
  rn = rt = 0;
  const double wt = 3 * wn, g = gamma_rel / wn;
  for (int k = 0; k < its; ++k) bipotential_step(wn * rn + qn, wt * rt + qt, mu, g, rn, rt);
}

TEST(Bipotential, SeparationWhenApproachIsNegativeFree) {
  double rn, rt;
  solve_local(2.0, 0.5, 0.3, 0.2, 0.5, 100, rn, rt);  // free velocity separating
  EXPECT_EQ(rn, 0.0);
  EXPECT_EQ(rt, 0.0);
}

TEST(Bipotential, StickSolutionCancelsVelocity) {
  double rn, rt;
  const double wn = 2.0, qn = -1.0, qt = 0.05, mu = 0.5;
  solve_local(wn, qn, qt, mu, 0.5, 200, rn, rt);
  EXPECT_NEAR(rn, -qn / wn, 1e-14);          // u_n = 0
  EXPECT_NEAR(rt, -qt / (3 * wn), 1e-14);    // u_t = 0, |rt| <= mu rn
}

TEST(Bipotential, SlipSolution) {
  double rn, rt;
  const double wn = 2.0, qn = -1.0, qt = 4.0, mu = 0.2;
  solve_local(wn, qn, qt, mu, 0.5, 400, rn, rt);
  // Slip: u_n = 0 -> rn = -qn/wn; rt = -mu rn sign(u_t), u_t = 3 wn rt + qt keeps its sign.
  EXPECT_NEAR(rn, 0.5, 1e-14);
  EXPECT_NEAR(rt, -0.1, 1e-14);
  EXPECT_GT(3 * wn * rt + qt, 0.0);
}

TEST(Bipotential, GammaAboveTwoThirdsDiverges) {
  // W_tt = 3 W_nn: one step contracts only for gamma < 2 / (3 W_nn) on a sticking contact.
  double rn, rt;
  solve_local(1.0, -1.0, 0.1, 0.5, 0.5, 200, rn, rt);
  EXPECT_NEAR(rn, 1.0, 1e-12);
  EXPECT_NEAR(rt, -0.1 / 3, 1e-12);
  solve_local(1.0, -1.0, 0.1, 0.5, 0.6, 200, rn, rt);  // still below 2/3: converges
  EXPECT_NEAR(rt, -0.1 / 3, 1e-12);
  solve_local(1.0, -1.0, 0.1, 0.5, 0.7, 201, rn, rt);  // |1 - 3 gamma W_nn| = 1.1 > 1
  EXPECT_GT(std::fabs(rt + 0.1 / 3), 1e-3);           // never settles on the solution
}
