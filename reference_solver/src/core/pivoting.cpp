#include "pivoting.hpp"

#include <Eigen/Dense>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "lemke.hpp"

namespace dem2d {

FcLemke fc2d_lemke(const FcSystem& s) {
  const int m = static_cast<int>(s.mu.size());
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(2 * s.W.nonZeros() + 3 * m);
  std::vector<double> q(3 * m, 0.0);
  for (int a = 0; a < m; ++a) {
    q[3 * a] = s.q[2 * a];
    q[3 * a + 1] = s.q[2 * a + 1];
  }
  // r_n = z_0, r_t = z_1 - mu z_0: the column of z_0 is W_.n - mu W_.t, that of z_1 W_.t.
  for (int row = 0; row < 2 * m; ++row) {
    const int a = row / 2, p = row % 2;
    for (FcSystem::Rows::InnerIterator it(s.W, row); it; ++it) {
      const int c = static_cast<int>(it.col()) / 2;
      if (it.col() % 2 == 0) {
        t.emplace_back(3 * a + p, 3 * c, it.value());
      } else {
        t.emplace_back(3 * a + p, 3 * c, -s.mu[c] * it.value());
        t.emplace_back(3 * a + p, 3 * c + 1, it.value());
      }
    }
  }
  for (int a = 0; a < m; ++a) {
    t.emplace_back(3 * a + 1, 3 * a + 2, 1.0);        // w_1 = u_t + lambda
    t.emplace_back(3 * a + 2, 3 * a, 2.0 * s.mu[a]);  // w_2 = 2 mu r_n - z_1
    t.emplace_back(3 * a + 2, 3 * a + 1, -1.0);
  }
  Eigen::SparseMatrix<double> M(3 * m, 3 * m);
  M.setFromTriplets(t.begin(), t.end());
  // A pivot changes one basic variable; measured on dumped oedometer steps 3-8 pivots per
  // contact, so 20 per LCP variable only stops a method that has lost its way.
  const LemkeResult lr = lexicolemke(M, q, 60 * m + 100);
  FcLemke res;
  res.solved = lr.solved;
  res.ray = lr.ray;
  res.pivots = lr.pivots;
  res.r.resize(2 * m);
  for (int a = 0; a < m; ++a) {
    res.r[2 * a] = lr.z[3 * a];
    res.r[2 * a + 1] = lr.z[3 * a + 1] - s.mu[a] * lr.z[3 * a];
  }
  return res;
}

namespace {

// The rows and columns of the contacts `keep` (2 per contact).
FcSystem restrict(const FcSystem& s, const std::vector<int>& keep) {
  const int m = static_cast<int>(s.mu.size()), k = static_cast<int>(keep.size());
  std::vector<int> at(m, -1);
  for (int i = 0; i < k; ++i) at[keep[i]] = i;
  std::vector<Eigen::Triplet<double>> t;
  FcSystem r;
  r.q.resize(2 * k);
  r.mu.resize(k);
  for (int i = 0; i < k; ++i) {
    const int a = keep[i];
    r.q[2 * i] = s.q[2 * a];
    r.q[2 * i + 1] = s.q[2 * a + 1];
    r.mu[i] = s.mu[a];
    for (int p = 0; p < 2; ++p)
      for (FcSystem::Rows::InnerIterator it(s.W, 2 * a + p); it; ++it) {
        const int b = at[it.col() / 2];
        if (b >= 0) t.emplace_back(2 * i + p, 2 * b + it.col() % 2, it.value());
      }
  }
  r.W = FcSystem::Rows(2 * k, 2 * k);
  r.W.setFromTriplets(t.begin(), t.end());
  return r;
}

}  // namespace

PivotResult pivot_solve(std::vector<Contact>& cs, Body* b, std::size_t nb,
                        const BodyMetric& metric, const NewtonOptions& o, int max_contacts) {
  const auto t0 = std::chrono::steady_clock::now();
  const int m = static_cast<int>(cs.size());
  PivotResult res;
  // In the solve's scale, impulses times w_ref = 1 / rho: W and q of order one.
  const FcSystem s = table_system(cs, b, nb, o, o.rho);
  const std::vector<double> old = table_impulses(cs);
  const std::vector<double> r0v = table_impulses(cs, o.rho);
  const Eigen::Map<const Eigen::VectorXd> r0(r0v.data(), 2 * m);
  const Eigen::Map<const Eigen::VectorXd> q(s.q.data(), 2 * m);
  // The LCP holds the contacts that the incoming iterate (Newton's best) loads or closes,
  // or that free motion closes; the others keep r = 0, which is their law while u_n >= 0.
  // Those the LCP's answer closes join it, and it is solved again.
  std::vector<char> in(m, 0);
  Eigen::VectorXd u = s.W * r0 + q;
  for (int a = 0; a < m; ++a)
    in[a] = r0[2 * a] != 0 || r0[2 * a + 1] != 0 || u[2 * a] <= 0 || s.q[2 * a] <= 0;
  Eigen::VectorXd r = Eigen::VectorXd::Zero(2 * m);
  for (int round = 0; round < 8; ++round) {
    std::vector<int> keep;
    for (int a = 0; a < m; ++a)
      if (in[a]) keep.push_back(a);
    res.lcp_contacts = static_cast<int>(keep.size());
    if (res.lcp_contacts > max_contacts) break;
    const FcLemke lk = fc2d_lemke(restrict(s, keep));
    res.pivots += lk.pivots;
    ++res.rounds;
    if (!lk.solved) break;
    r.setZero();
    for (std::size_t i = 0; i < keep.size(); ++i) {
      r[2 * keep[i]] = lk.r[2 * i];
      r[2 * keep[i] + 1] = lk.r[2 * i + 1];
    }
    u = s.W * r + q;
    bool grew = false;
    for (int a = 0; a < m; ++a)
      if (!in[a] && u[2 * a] < 0) in[a] = grew = true;
    if (!grew) {
      res.solved = true;
      break;
    }
  }
  if (res.solved) {
    std::vector<double> rr(2 * m);
    for (int k = 0; k < 2 * m; ++k) rr[k] = o.rho * r[k];
    apply_impulses(cs, b, nb, metric, rr);
    res.residual = contact_residual(cs, b, o.rho, o.qnorm, o.qn, o.qt);
    res.converged = res.residual <= o.tolerance;
    if (!res.converged) apply_impulses(cs, b, nb, metric, old);
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (std::getenv("DEM2D_TRACE"))
    std::fprintf(stderr, "pivoting: %d contacts, %d in the LCP, %d rounds, %d pivots, %s, residual %g, %.3g s\n",
                 m, res.lcp_contacts, res.rounds, res.pivots, res.solved ? "solved" : "not solved",
                 res.residual, res.seconds);
  return res;
}

}  // namespace dem2d
