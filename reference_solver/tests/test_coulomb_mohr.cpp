// Coulomb-Mohr in each quadrant of the principal stresses (tension positive).
#include <gtest/gtest.h>

#include <cmath>

#include "coulomb_mohr.hpp"
#include "stress.hpp"

using namespace dem2d;

static const double st = 0.5e6, sc = 5e6;

TEST(CoulombMohr, BothTensile) {
  EXPECT_EQ(cm_quadrant(0.6e6, 0.1e6), Quadrant::Tension);
  EXPECT_TRUE(coulomb_mohr_fails(0.5e6, 0.2e6, st, sc));
  EXPECT_FALSE(coulomb_mohr_fails(0.49e6, 0.2e6, st, sc));
}

TEST(CoulombMohr, BothCompressive) {
  EXPECT_EQ(cm_quadrant(-1e6, -3e6), Quadrant::Compression);
  EXPECT_TRUE(coulomb_mohr_fails(-1e6, -5e6, st, sc));
  EXPECT_FALSE(coulomb_mohr_fails(-4.9e6, -4.99e6, st, sc));
}

TEST(CoulombMohr, MixedQuadrant) {
  EXPECT_EQ(cm_quadrant(0.1e6, -1e6), Quadrant::Mixed);
  // s1/st - s2/sc = 1 on the line: (0.25e6, -2.5e6) is on it.
  EXPECT_TRUE(coulomb_mohr_fails(0.25e6, -2.5e6, st, sc));
  EXPECT_FALSE(coulomb_mohr_fails(0.25e6, -2.4e6, st, sc));
  EXPECT_TRUE(coulomb_mohr_fails(0.3e6, -2.4e6, st, sc));
}

TEST(CoulombMohr, ContinuousAtQuadrantEdges) {
  // Uniaxial compression and uniaxial tension give the strengths.
  EXPECT_TRUE(coulomb_mohr_fails(0.0, -sc, st, sc));
  EXPECT_FALSE(coulomb_mohr_fails(0.0, -sc * (1 - 1e-9), st, sc));
  EXPECT_TRUE(coulomb_mohr_fails(st, 0.0, st, sc));
  EXPECT_FALSE(coulomb_mohr_fails(st * (1 - 1e-9), 0.0, st, sc));
}

TEST(Principal, DirectionsAndOrder) {
  double s1, s2, phi;
  principal(0.0, -2.0, 0.0, s1, s2, phi);  // uniaxial y compression: s1 along x
  EXPECT_DOUBLE_EQ(s1, 0.0);
  EXPECT_DOUBLE_EQ(s2, -2.0);
  EXPECT_DOUBLE_EQ(phi, 0.0);
  principal(-2.0, 0.0, 0.0, s1, s2, phi);  // x compression: s1 along y
  EXPECT_DOUBLE_EQ(phi, M_PI / 2);
  principal(1.0, 1.0, 1.0, s1, s2, phi);  // pure shear plus mean: s1 at 45 degrees
  EXPECT_NEAR(s1, 2.0, 1e-15);
  EXPECT_NEAR(s2, 0.0, 1e-15);
  EXPECT_NEAR(phi, M_PI / 4, 1e-15);
}
