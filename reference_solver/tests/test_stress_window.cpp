// The criterion's window (stress_window.hpp): means over K = round(tau/h) steps, K = 1 the
// step itself; a fragment's window starts empty; an impulse gives impulse / tau whatever h.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"

using namespace dem2d;
using namespace dem2d_test;

namespace {
std::array<double, kWalls> walls(double f) { return {f, 0, 0, 2 * f}; }
}  // namespace

TEST(StressWindow, StepsFromTau) {
  EXPECT_EQ(StressWindow::steps_for(0.0, 1e-5), 1);
  EXPECT_EQ(StressWindow::steps_for(1e-4, 1e-5), 10);
  EXPECT_EQ(StressWindow::steps_for(1e-4, 1.25e-6), 80);
  EXPECT_EQ(StressWindow::steps_for(1e-4, 3e-5), 3);  // rounded
}

TEST(StressWindow, OneStepIsTheStepItself) {
  StressWindow w(1);
  std::vector<std::int64_t> ids = {0, 1};
  for (double v : {1.0, 0.1 + 0.2, 7e-3}) {
    std::vector<Tensor2> s = {{v, 2 * v, 3 * v, 4 * v}, {-v, 0, 0, v}};
    w.push(ids, s, walls(v));
    EXPECT_EQ(w.mean_sums()[0][3], 4 * v);  // exactly, not up to round-off
    EXPECT_EQ(w.mean_sums()[1][0], -v);
    EXPECT_EQ(w.mean_wall_force(kPiston), 2 * v);
  }
}

TEST(StressWindow, ConstantLoadAndNewbornGrains) {
  StressWindow w(4);
  std::vector<std::int64_t> ids = {3, 5};
  std::vector<Tensor2> s = {{1, 0, 0, 1}, {2, 0, 0, 2}};
  for (int k = 0; k < 2; ++k) w.push(ids, s, walls(1));
  EXPECT_DOUBLE_EQ(w.mean_sums()[0][0], 0.5);  // two of four steps: t = 0 counts as zero
  for (int k = 0; k < 5; ++k) w.push(ids, s, walls(1));
  EXPECT_DOUBLE_EQ(w.mean_sums()[1][0], 2.0);
  // Grain 3 breaks into 6 and 7: they start with an empty window; grain 5 keeps its own.
  w.follow({5, 6, 7});
  EXPECT_DOUBLE_EQ(w.mean_sums()[0][0], 2.0);
  EXPECT_EQ(w.mean_sums()[1][0], 0.0);
  std::vector<Tensor2> s2 = {{2, 0, 0, 2}, {4, 0, 0, 4}, {8, 0, 0, 8}};
  w.push({5, 6, 7}, s2, walls(1));
  EXPECT_DOUBLE_EQ(w.mean_sums()[1][0], 1.0);
  EXPECT_DOUBLE_EQ(w.mean_sums()[2][3], 2.0);
}

// An impact: impulse P delivered in one step of h gives a force P/h, growing as h -> 0;
// its window mean is P/tau for every h.
TEST(StressWindow, ImpulseGivesImpulseOverTau) {
  const double P = 3e-3, tau = 1e-4;
  for (double h : {1e-5, 2.5e-6, 3.125e-7}) {
    StressWindow w(StressWindow::steps_for(tau, h));
    std::vector<std::int64_t> ids = {0};
    w.push(ids, {{0, 0, 0, P / h}}, walls(P / h));
    for (int k = 1; k < w.steps(); ++k) w.push(ids, {{0, 0, 0, 0}}, walls(0));
    EXPECT_NEAR(w.mean_sums()[0][3], P / tau, 1e-12 * P / tau) << h;
    EXPECT_NEAR(w.mean_wall_force(kFloor), P / tau, 1e-12 * P / tau) << h;
    w.push(ids, {{0, 0, 0, 0}}, walls(0));  // the impact leaves the window
    EXPECT_NEAR(w.mean_sums()[0][3], 0.0, 1e-12 * P / tau);
  }
}
