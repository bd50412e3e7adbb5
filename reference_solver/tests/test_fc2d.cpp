// The local problem dump (Siconos fc2d text format) and `local-solve`: a dumped step
// reads back, its W is the Delassus operator of the discs (W_tt = 3 W_nn on a disc-wall
// contact, symmetric), and the same Gauss-Seidel/bipotential solves it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fc2d.hpp"
#include "local_solve.hpp"
#include "helpers.hpp"
#include "run.hpp"

using namespace dem2d;
using namespace dem2d_test;

TEST(Fc2d, DumpReadSolve) {
  Fc2dProblem p = read_fc2d(dump_column_step(5));
  ASSERT_EQ(p.contacts, 3);  // floor-0, 0-1, 1-2
  // Symmetry and the disc-wall block.
  for (int a = 0; a < p.contacts; ++a)
    for (size_t k = 0; k < p.cols[a].size(); ++k) {
      const int b = p.cols[a][k];
      bool found = false;
      for (size_t l = 0; l < p.cols[b].size(); ++l)
        if (p.cols[b][l] == a) {
          found = true;
          for (int e = 0; e < 4; ++e)
            EXPECT_NEAR(p.vals[a][4 * k + e], p.vals[b][4 * l + (e == 1 ? 2 : e == 2 ? 1 : e)], 1e-12);
        }
      EXPECT_TRUE(found);
    }
  bool wall_block = false;
  for (int a = 0; a < p.contacts; ++a) {
    auto w = p.diag(a);
    EXPECT_GT(w[0], 0);
    EXPECT_NEAR(w[1], 0.0, 1e-12 * w[0]);
    if (std::fabs(w[3] - 3 * w[0]) <= 1e-9 * w[0]) wall_block = true;
  }
  EXPECT_TRUE(wall_block);
  LocalSolveOptions lo;
  lo.tolerance = 1e-10;
  lo.max_iterations = 100000;
  LocalSolveResult r = local_solve(p, lo);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.residual, 1e-10);
  // The column at rest: u = 0 at every contact, normal impulses positive.
  double qmax = 0;
  for (double v : p.q) qmax = std::max(qmax, std::fabs(v));
  for (int a = 0; a < p.contacts; ++a) {
    EXPECT_GT(r.r[2 * a], 0);
    EXPECT_NEAR(r.u[2 * a], 0.0, 1e-8 * qmax);
  }
  EXPECT_EQ(fc2d_residual(p, r.r), r.residual);
}

TEST(Fc2d, ReportsWhenTheToleranceIsNotReached) {
  const std::string dump = dump_column_step(1);
  Fc2dProblem p = read_fc2d(dump);
  LocalSolveOptions lo;
  lo.tolerance = 1e-14;
  lo.max_iterations = 3;
  EXPECT_FALSE(local_solve(p, lo).converged);
  EXPECT_EQ(local_solve_command({dump, "--tolerance", "1e-14", "--max-iterations", "3"}), 3);
}
