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

FcSystem table_system(const std::vector<Contact>& cs, const Body* b, std::size_t nb,
                       const NewtonOptions& o, double scale) {
  const std::size_t m = cs.size();
  FcSystem s;
  s.W = scale * delassus(cs, b, nb);
  s.q.resize(2 * m);
  s.mu.resize(m);
  for (std::size_t a = 0; a < m; ++a) {
    s.q[2 * a] = o.qn[a];
    s.q[2 * a + 1] = o.qt[a];
    s.mu[a] = cs[a].mu;  // grain-grain or grain-wall
  }
  return s;
}

std::vector<double> table_impulses(const std::vector<Contact>& cs, double scale) {
  std::vector<double> r(2 * cs.size());
  for (std::size_t a = 0; a < cs.size(); ++a) {
    r[2 * a] = cs[a].rn / scale;
    r[2 * a + 1] = cs[a].rt / scale;
  }
  return r;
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

TableProblem::TableProblem(std::vector<Contact>& cs, Body* b, std::size_t nb,
                           const BodyMetric& metric, const NewtonOptions& o)
    : s(table_system(cs, b, nb, o)) {
  // The acceptance test sees the bodies as the stepper will: velocities rebuilt from r.
  residual = [&cs, b, nb, &metric, &o](const std::vector<double>& x) {
    apply_impulses(cs, b, nb, metric, x);
    return contact_residual(cs, b, o.rho, o.qnorm, o.qn, o.qt);
  };
  // The fallback is the project's own sweep (c.gamma, table order, local blocks).
  sweeps = [&cs, b, nb, &metric, &o](std::vector<double>& x, int n) {
    apply_impulses(cs, b, nb, metric, x);
    double d2, r2;
    for (int k = 0; k < n; ++k)
      gs_sweep(cs, b, o.local_iterations, o.wn, o.wt, d2, r2, false);
    x = table_impulses(cs);
  };
}

NewtonResult newton_solve(std::vector<Contact>& cs, Body* b, std::size_t nb,
                          const BodyMetric& metric, const NewtonOptions& o,
                          const ColdTryFn& cold) {
  const auto t0 = std::chrono::steady_clock::now();
  const TableProblem p(cs, b, nb, metric, o);
  std::vector<double> r = table_impulses(cs);
  NewtonResult res = newton_iterate(p.s, r, o, p.residual, p.sweeps, cold);
  res.residual = p.residual(r);  // leaves the table and the bodies at the returned r
  res.converged = res.finite && res.residual <= o.tolerance;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace dem2d
