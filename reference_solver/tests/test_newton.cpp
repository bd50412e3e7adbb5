// The natural map's generalised Jacobian J = A + B W against finite differences.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <random>

#include "delassus.hpp"
#include "natural_map.hpp"

using namespace dem2d;

// J = A + B W against central differences of Phi(r) = natural_map(r, W r + q), at random
// points, wherever the regime and sign(u_t) do not change within the stencil.
TEST(NaturalMap, JacobianMatchesFiniteDifferences) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const int m = 5;
  int checked[3] = {0, 0, 0};
  for (int trial = 0; trial < 300; ++trial) {
    // W = H M^-1 H^T of random contacts among 3 discs and a wall.
    std::vector<Contact> cs;
    std::vector<Body> b(4, Body{0, 0, 0, 1.0, 1.0, 2.0});
    b[3] = Body{0, 0, 0, 0, 0, 0};
    const int pairs[m][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {2, 3}};
    for (auto& pr : pairs) {
      const double ang = M_PI * U(gen);
      cs.push_back(Contact{pr[0], pr[1], std::cos(ang), std::sin(ang), 0.5 + 0.3 * U(gen),
                           pr[1] == 3 ? 0.0 : 0.5 + 0.3 * U(gen), 0, 0, 0, 0});
    }
    const SparseRows W = delassus(cs, b.data(), b.size());
    const Eigen::MatrixXd Wd(W);
    Eigen::VectorXd r(2 * m), q(2 * m);
    for (int e = 0; e < 2 * m; ++e) r[e] = U(gen), q[e] = U(gen);
    const double mu = 0.3, rho[m] = {0.7, 1.1, 0.4, 0.9, 1.3};
    auto phi = [&](const Eigen::VectorXd& x, Eigen::VectorXd& out, NaturalMapRow* rows) {
      const Eigen::VectorXd u = Wd * x + q;
      out.resize(2 * m);
      for (int a = 0; a < m; ++a) {
        NaturalMapRow row = natural_map(x[2 * a], x[2 * a + 1], u[2 * a], u[2 * a + 1], mu, rho[a]);
        out[2 * a] = row.phi[0];
        out[2 * a + 1] = row.phi[1];
        if (rows) rows[a] = row;
      }
      return u;
    };
    NaturalMapRow rows[m];
    Eigen::VectorXd f0;
    const Eigen::VectorXd u0 = phi(r, f0, rows);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2 * m, 2 * m);
    for (int a = 0; a < m; ++a)
      for (int p = 0; p < 2; ++p) {
        for (int c = 0; c < 2; ++c) J(2 * a + p, 2 * a + c) += rows[a].A[2 * p + c];
        for (int q2 = 0; q2 < 2; ++q2) J.row(2 * a + p) += rows[a].B[2 * p + q2] * Wd.row(2 * a + q2);
      }
    const double h = 1e-6;
    for (int j = 0; j < 2 * m; ++j) {
      Eigen::VectorXd rp = r, rm = r, fp, fm;
      rp[j] += h;
      rm[j] -= h;
      NaturalMapRow rwp[m], rwm[m];
      const Eigen::VectorXd up = phi(rp, fp, rwp), um = phi(rm, fm, rwm);
      bool smooth = true;
      for (int a = 0; a < m; ++a)
        smooth = smooth && rwp[a].regime == rows[a].regime && rwm[a].regime == rows[a].regime &&
                 (up[2 * a + 1] > 0) == (u0[2 * a + 1] > 0) &&
                 (um[2 * a + 1] > 0) == (u0[2 * a + 1] > 0) &&
                 std::memcmp(rwp[a].A, rows[a].A, sizeof rows[a].A) == 0 &&
                 std::memcmp(rwm[a].A, rows[a].A, sizeof rows[a].A) == 0;
      if (!smooth) continue;
      const Eigen::VectorXd fd = (fp - fm) / (2 * h);
      for (int e = 0; e < 2 * m; ++e)
        ASSERT_NEAR(fd[e], J(e, j), 1e-7 * (1 + std::fabs(J(e, j)))) << "trial " << trial;
      for (int a = 0; a < m; ++a)
        if (J.col(j).segment(2 * a, 2).norm() > 0) ++checked[static_cast<int>(rows[a].regime)];
    }
  }
  // Each regime's blocks were exercised.
  for (int g = 0; g < 3; ++g) EXPECT_GT(checked[g], 50) << "regime " << g;
}
