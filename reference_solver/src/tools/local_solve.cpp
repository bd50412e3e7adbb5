#include "local_solve.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "anderson.hpp"
#include "bipotential.hpp"
#include "certificate.hpp"
#include "fc2d_newton.hpp"
#include "json.hpp"
#include "pivoting.hpp"
#include "pyfmt.hpp"

namespace dem2d {

LocalSolveResult local_solve(const Fc2dProblem& p, const LocalSolveOptions& o) {
  LocalSolveResult res;
  const auto t0 = std::chrono::steady_clock::now();
  const int nc = p.contacts;
  res.r.assign(2 * nc, 0.0);
  std::vector<std::array<double, 4>> d(nc);
  std::vector<double> gam(nc);
  for (int a = 0; a < nc; ++a) {
    auto w = p.diag(a);
    d[a] = {w[0], w[1], w[2], w[3]};
    gam[a] = w[0] > 0 ? o.gamma / w[0] : 0.0;
  }
  Anderson aa;
  VectorImpulses imp{res.r, p.mu};
  std::vector<double> wn(nc);
  for (int a = 0; a < nc; ++a) wn[a] = d[a][0];
  if (o.anderson > 0) aa.start(o.anderson, imp, wn.data());
  for (int k = 1; k <= (o.newton_only ? 0 : o.max_iterations); ++k) {
    if (k > 1 && aa.on() && (k - 1) % Anderson::kPeriod == 0) aa.step(imp);
    double sd = 0, sr = 0;
    for (int a = 0; a < nc; ++a) {
      double un, ut;
      fc2d_row(p, res.r, a, un, ut);
      const double rn0 = res.r[2 * a], rt0 = res.r[2 * a + 1];
      double rn = rn0, rt = rt0;
      const double mu = p.mu[a];
      for (int l = 0; l < o.local_iterations; ++l) {
        const double pn = rn, pt = rt;
        const double dn = rn - rn0, dt = rt - rt0;
        bipotential_step(un + d[a][0] * dn + d[a][1] * dt, ut + d[a][2] * dn + d[a][3] * dt, mu,
                         gam[a], rn, rt);
        if (rn == pn && rt == pt) break;
      }
      sd += (rn - rn0) * (rn - rn0) + (rt - rt0) * (rt - rt0);
      sr += rn * rn + rt * rt;
      res.r[2 * a] = rn;
      res.r[2 * a + 1] = rt;
    }
    res.iterations = k;
    if (!std::isfinite(sd) || !std::isfinite(sr)) {
      res.finite = false;
      break;
    }
    res.change = sr > 0 ? std::sqrt(sd / sr) : 0.0;
    if (res.change <= o.tolerance || k % 10 == 0) {
      res.residual = fc2d_residual(p, res.r);
      if (res.residual <= o.tolerance) {
        res.converged = true;
        break;
      }
    }
  }
  const bool newton = o.newton || o.newton_only;
  auto both = [&](const std::vector<double>& r) {
    return std::max(fc2d_residual(p, r), fc2d_w_residual(p, r));
  };
  if (o.newton_only || (o.newton && res.finite && !(both(res.r) <= o.tolerance))) {
    NewtonKnobs k = o.newton_knobs;
    k.tolerance = o.tolerance;
    res.newton = fc2d_newton(p, res.r, k, o.gamma);
  }
  if (o.lemke && res.finite && !(both(res.r) <= o.tolerance)) {
    const FcLemke lk = fc2d_lemke(fc_system(p));
    res.lemke_pivots = lk.pivots;
    res.lemke_solved = lk.solved;
    if (lk.solved) res.r = lk.r;
  }
  res.residual = fc2d_residual(p, res.r, &res.u);
  if (newton || o.lemke) {
    res.w_residual = fc2d_w_residual(p, res.r);
    res.finite = res.finite && std::isfinite(res.residual);
  }
  res.converged = res.finite && res.residual <= o.tolerance &&
                  (!(newton || o.lemke) || res.w_residual <= o.tolerance);
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

int local_solve_command(const std::vector<std::string>& a) {
  std::string problem, out;
  LocalSolveOptions o;
  bool certificate = false;
  try {
    for (size_t k = 0; k < a.size(); ++k) {
      auto val = [&]() -> std::string {
        if (k + 1 >= a.size()) throw std::invalid_argument(a[k] + " needs a value");
        return a[++k];
      };
      if (a[k] == "--tolerance") o.tolerance = std::stod(val());
      else if (a[k] == "--max-iterations") o.max_iterations = std::stoi(val());
      else if (a[k] == "--gamma") o.gamma = std::stod(val());
      else if (a[k] == "--local-iterations") o.local_iterations = std::stoi(val());
      else if (a[k] == "--anderson") o.anderson = std::stoi(val());
      else if (a[k] == "--newton") o.newton = true;
      else if (a[k] == "--newton-only") o.newton_only = true;
      else if (a[k] == "--lemke") o.lemke = true;
      else if (a[k] == "--newton-max-iterations") o.newton_knobs.max_iterations = std::stoi(val());
      else if (a[k] == "--newton-gamma") o.newton_knobs.gamma = std::stod(val());
      else if (a[k] == "--newton-reg") o.newton_knobs.reg_factor = std::stod(val());
      else if (a[k] == "--newton-reg-min") o.newton_knobs.reg_min = std::stod(val());
      else if (a[k] == "--newton-reg-max") o.newton_knobs.reg_max = std::stod(val());
      else if (a[k] == "--newton-fallback-sweeps") o.newton_knobs.fallback_sweeps = std::stoi(val());
      else if (a[k] == "--newton-nonmonotone") o.newton_knobs.nonmonotone = std::stoi(val());
      else if (a[k] == "--newton-restart") o.newton_knobs.restart_cold = std::stoi(val()) != 0;
      else if (a[k] == "--newton-warm-iterations") o.newton_knobs.warm_iterations = std::stoi(val());
      else if (a[k] == "--newton-stall") o.newton_knobs.stall_window = std::stoi(val());
      else if (a[k] == "--newton-line-search") o.newton_knobs.line_search_steps = std::stoi(val());
      else if (a[k] == "--certificate") certificate = true;
      else if (a[k] == "--out") out = val();
      else if (!a[k].empty() && a[k][0] == '-') throw std::invalid_argument("unknown option " + a[k]);
      else problem = a[k];
    }
    if (problem.empty()) throw std::invalid_argument("a problem file is required");
    Fc2dProblem p = read_fc2d(problem);
    LocalSolveResult r = local_solve(p, o);
    std::cout << problem << ": " << p.contacts << " contacts, " << r.iterations
              << " Gauss-Seidel sweeps, ";
    if (o.newton || o.newton_only)
      std::cout << r.newton.iterations << " Newton iterations (" << r.newton.factorizations
                << " factorisations, " << r.newton.line_search_failures << " line-search failures, "
                << r.newton.restarts << " restarts, " << fmt_g(r.newton.seconds, 4) << " s), ";
    if (r.lemke_pivots >= 0)
      std::cout << "Lemke " << r.lemke_pivots << " pivots"
                << (r.lemke_solved ? "" : " (no solution found)") << ", ";
    std::cout << fmt_g(r.seconds, 4) << " s, residual " << fmt_g(r.residual, 4);
    if (o.newton || o.newton_only || o.lemke) std::cout << " (W-form " << fmt_g(r.w_residual, 4) << ")";
    std::cout << " (tolerance " << fmt_g(o.tolerance, 3) << "): "
              << (r.converged ? "converged"
                              : (r.finite ? "DID NOT reach the tolerance" : "DIVERGED (NaN/Inf)"))
              << "\n";
    bool proven = false;
    if (certificate) {
      const Certificate c = normal_infeasibility(p);
      std::cout << "certificate: " << c.summary << "\n";
      proven = c.infeasible;
    }
    if (!out.empty()) {
      std::ofstream f(out);
      f << "contact,rn,rt,un,ut\n";
      for (int c = 0; c < p.contacts; ++c)
        f << c << "," << py_repr(r.r[2 * c]) << "," << py_repr(r.r[2 * c + 1]) << ","
          << py_repr(r.u[2 * c]) << "," << py_repr(r.u[2 * c + 1]) << "\n";
    }
    return r.converged ? 0 : (proven ? 4 : 3);
  } catch (const std::exception& e) {
    std::cerr << "dem2d local-solve: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace dem2d
