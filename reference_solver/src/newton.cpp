#include "newton.hpp"

#include <chrono>

#include "delassus.hpp"

namespace dem2d {

void apply_impulses(std::vector<Contact>& cs, Body* b, std::size_t nb, const BodyMetric& metric,
                    const std::vector<double>& r) {
  for (std::size_t k = 0; k < nb; ++k) {
    b[k].vx = metric.free[k].vx;
    b[k].vy = metric.free[k].vy;
    b[k].w = metric.free[k].w;
  }
  for (std::size_t a = 0; a < cs.size(); ++a) {
    cs[a].rn = r[2 * a];
    cs[a].rt = r[2 * a + 1];
    if (cs[a].rn != 0 || cs[a].rt != 0) push_impulse(cs[a], b, cs[a].rn, cs[a].rt);
  }
}

NewtonOptions newton_options(const SolveOptions& o) {
  NewtonOptions n;
  n.tolerance = o.tolerance;
  n.rho = o.rho;
  n.qnorm = o.qnorm;
  n.qn = o.qn;
  n.qt = o.qt;
  n.wn = o.wn;
  n.wt = o.wt;
  n.local_iterations = o.local_iterations;
  return n;
}

NewtonResult newton_solve(std::vector<Contact>& cs, Body* b, std::size_t nb,
                          const BodyMetric& metric, const NewtonOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t m = cs.size();
  FcSystem s;
  s.W = delassus(cs, b, nb);
  s.q.resize(2 * m);
  for (std::size_t a = 0; a < m; ++a) {
    s.q[2 * a] = o.qn[a];
    s.q[2 * a + 1] = o.qt[a];
  }
  s.mu.resize(m);
  for (std::size_t a = 0; a < m; ++a) s.mu[a] = cs[a].mu;  // grain-grain or grain-wall
  std::vector<double> r(2 * m);
  for (std::size_t a = 0; a < m; ++a) {
    r[2 * a] = cs[a].rn;
    r[2 * a + 1] = cs[a].rt;
  }
  // The acceptance test sees the bodies as the stepper will: velocities rebuilt from r.
  auto residual = [&](const std::vector<double>& x) {
    apply_impulses(cs, b, nb, metric, x);
    return contact_residual(cs, b, o.rho, o.qnorm, o.qn, o.qt);
  };
  // The fallback is the project's own sweep (c.gamma, table order, local blocks).
  auto sweeps = [&](std::vector<double>& x, int n) {
    apply_impulses(cs, b, nb, metric, x);
    double d2, r2;
    for (int k = 0; k < n; ++k)
      gs_sweep(cs, b, o.local_iterations, o.wn, o.wt, d2, r2, false);
    for (std::size_t a = 0; a < m; ++a) {
      x[2 * a] = cs[a].rn;
      x[2 * a + 1] = cs[a].rt;
    }
  };
  NewtonResult res = newton_iterate(s, r, o, residual, sweeps);
  res.residual = residual(r);  // leaves the table and the bodies at the returned r
  res.converged = res.finite && res.residual <= o.tolerance;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace dem2d
