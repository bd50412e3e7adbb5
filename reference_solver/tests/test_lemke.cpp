// Lexicographic Lemke (lemke.hpp) and the frictional contact problem as an LCP
// (pivoting.hpp): exact answers on small LCPs, a degenerate one, a ray (no solution), and
// a disc on the floor sticking, sliding either way and lifting off.
#include <gtest/gtest.h>

#include <cmath>

#include "lemke.hpp"
#include "pivoting.hpp"

using namespace dem2d;

namespace {

Eigen::SparseMatrix<double> dense(std::initializer_list<std::initializer_list<double>> rows) {
  const int n = static_cast<int>(rows.size());
  Eigen::SparseMatrix<double> M(n, n);
  int i = 0;
  for (auto row : rows) {
    int j = 0;
    for (double v : row) {
      if (v != 0) M.insert(i, j) = v;
      ++j;
    }
    ++i;
  }
  return M;
}

// One contact on the floor, W = diag(wn, wt) (a disc: wt = 3 wn, rolling included).
FcSystem one_contact(double qn, double qt, double mu) {
  FcSystem s;
  s.W = FcSystem::Rows(2, 2);
  s.W.insert(0, 0) = 1.0;
  s.W.insert(1, 1) = 3.0;
  s.q = {qn, qt};
  s.mu = {mu};
  return s;
}

}  // namespace

TEST(Lemke, PositiveQIsTheTrivialSolution) {
  const LemkeResult r = lexicolemke(dense({{2, 1}, {1, 2}}), {1.0, 0.5}, 100);
  EXPECT_TRUE(r.solved);
  EXPECT_EQ(r.pivots, 0);
  EXPECT_EQ(r.z[0], 0.0);
  EXPECT_EQ(r.w[1], 0.5);
}

TEST(Lemke, AllActiveIsTheLinearSolve) {
  // M z = -q: z = M^-1 (5, 6) = (4/3, 7/3).
  const LemkeResult r = lexicolemke(dense({{2, 1}, {1, 2}}), {-5.0, -6.0}, 100);
  ASSERT_TRUE(r.solved);
  EXPECT_NEAR(r.z[0], 4.0 / 3.0, 1e-14);
  EXPECT_NEAR(r.z[1], 7.0 / 3.0, 1e-14);
  EXPECT_NEAR(r.w[0], 0.0, 1e-14);
  EXPECT_NEAR(r.w[1], 0.0, 1e-14);
}

TEST(Lemke, MixedActiveSet) {
  // z = (3, 0), w = (0, 2): w_1 = 1 * 3 - 1 = 2 >= 0.
  const LemkeResult r = lexicolemke(dense({{1, 0}, {1, 1}}), {-3.0, -1.0}, 100);
  ASSERT_TRUE(r.solved);
  EXPECT_NEAR(r.z[0], 3.0, 1e-14);
  EXPECT_NEAR(r.z[1], 0.0, 1e-14);
  EXPECT_NEAR(r.w[1], 2.0, 1e-14);
}

TEST(Lemke, DegenerateTiesEndOnASolution) {
  // Equal q entries and a rank-one coupling: every ratio test after the first ties.
  const LemkeResult r =
      lexicolemke(dense({{1, 1, 1}, {1, 1, 1}, {1, 1, 1}}), {-1.0, -1.0, -1.0}, 100);
  ASSERT_TRUE(r.solved);
  double sum = 0;
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(r.z[i], 0.0);
    sum += r.z[i];
  }
  EXPECT_NEAR(sum, 1.0, 1e-14);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.w[i], 0.0, 1e-14);
}

TEST(Lemke, NoSolutionEndsOnARay) {
  // w = -z - 1 >= 0 has no z >= 0.
  const LemkeResult r = lexicolemke(dense({{-1}}), {-1.0}, 100);
  EXPECT_FALSE(r.solved);
  EXPECT_TRUE(r.ray);
}

TEST(FcLemke, DiscSticks) {
  // u_t = 3 r_t + 0.3 = 0 at r_t = -0.1, within mu r_n = 0.2 (r_n = 1 from u_n = r_n - 1).
  const FcLemke r = fc2d_lemke(one_contact(-1.0, 0.3, 0.2));
  ASSERT_TRUE(r.solved);
  EXPECT_NEAR(r.r[0], 1.0, 1e-14);
  EXPECT_NEAR(r.r[1], -0.1, 1e-14);
}

TEST(FcLemke, DiscSlidesEitherWay) {
  // Sticking would need |r_t| = 2/3 > mu r_n: sliding, r_t = -sign(u_t) mu r_n.
  for (double qt : {2.0, -2.0}) {
    const FcLemke r = fc2d_lemke(one_contact(-1.0, qt, 0.2));
    ASSERT_TRUE(r.solved);
    EXPECT_NEAR(r.r[0], 1.0, 1e-14);
    EXPECT_NEAR(r.r[1], qt > 0 ? -0.2 : 0.2, 1e-14);
  }
}

TEST(FcLemke, SeparatingDiscCarriesNothing) {
  const FcLemke r = fc2d_lemke(one_contact(0.5, 2.0, 0.2));
  ASSERT_TRUE(r.solved);
  EXPECT_EQ(r.r[0], 0.0);
  EXPECT_EQ(r.r[1], 0.0);
}
