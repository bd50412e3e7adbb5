#include "gauss_seidel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <tuple>

#include "anderson.hpp"
#include "bipotential.hpp"
#include "contact_kernel.hpp"
#include "contact_view.hpp"

namespace dem2d {

namespace {
constexpr std::size_t kStreams = 4;

// One contact: local bipotential solve, then the impulse increment pushed into the bodies.
template <bool Sums>
inline void solve_contact(Contact& c, Body* b, int local_iterations, double wn, double wt,
                          const double* s, double& sd, double& sr) {
  const double mu = c.mu;
  Body& bi = b[c.i];
  Body& bj = b[c.j];
  const double tx = -c.ny, ty = c.nx;
  const double dvx = bj.vx - bi.vx, dvy = bj.vy - bi.vy;
  // Relative velocity of j with respect to i at the contact point, in [n, t].
  const double un = dvx * c.nx + dvy * c.ny + c.shift;
  const double ut = dvx * tx + dvy * ty - c.rj * bj.w - c.ri * bi.w;
  const double rn0 = c.rn, rt0 = c.rt;
  double rn = rn0, rt = rt0;
  if (s) {
    bipotential_step_s(un, ut, *s, mu, c.gamma, rn, rt);
    for (int l = 1; l < local_iterations; ++l) {
      const double pn = rn, pt = rt;
      bipotential_step_s(un + wn * (rn - rn0), ut + wt * (rt - rt0), *s, mu, c.gamma, rn, rt);
      if (rn == pn && rt == pt) break;
    }
  } else {
    bipotential_step(un, ut, mu, c.gamma, rn, rt);
    // Further local steps see u through the local block: u = u0 + W_aa (r - r0).
    for (int l = 1; l < local_iterations; ++l) {
      const double pn = rn, pt = rt;
      bipotential_step(un + wn * (rn - rn0), ut + wt * (rt - rt0), mu, c.gamma, rn, rt);
      if (rn == pn && rt == pt) break;  // local fixed point reached
    }
  }
  const double dn = rn - rn0, dt = rt - rt0;
  if (Sums) sr += rn * rn + rt * rt;
  if (dn == 0 && dt == 0) return;  // an open contact staying open: nothing to push
  push_impulse(c, b, dn, dt);
  c.rn = rn;
  c.rt = rt;
  if (Sums) sd += dn * dn + dt * dt;
}

template <bool Sums>
void sweep(std::vector<Contact>& cs, Body* b, int local_iterations, const double* wn,
           const double* wt, const double* s, double& d2, double& r2) {
  double sd = 0, sr = 0;
  const std::size_t n = cs.size();
  // The order interleaves S streams over S consecutive blocks of the table: contacts
  // k, k + n/S, k + 2n/S, ... are solved in turn. Within a block the order is the
  // table's (by grain id, i.e. through space), so each block is an ordinary sweep; but
  // consecutive contacts now touch different grains, and the processor overlaps their
  // long dependency chains instead of waiting on each store (measured: 10 % faster on
  // oedometer32, as fast on settled packings). Deterministic. (Alternating the sweep
  // direction, symmetric Gauss-Seidel, was measured to need more sweeps here.)
  const std::size_t S = n >= 256 ? kStreams : 1, m = n / S;
  const bool local = local_iterations > 1 && wn && wt;
  auto solve = [&](std::size_t k) {
    solve_contact<Sums>(cs[k], b, local ? local_iterations : 1, local ? wn[k] : 0.0,
                        local ? wt[k] : 0.0, s ? s + k : nullptr, sd, sr);
  };
  for (std::size_t k = 0; k < m; ++k)
    for (std::size_t s = 0; s < S; ++s) solve(k + s * m);
  for (std::size_t k = S * m; k < n; ++k) solve(k);
  d2 = sd;
  r2 = sr;
}
}  // namespace

void gs_sweep(std::vector<Contact>& cs, Body* b, int local_iterations, const double* wn,
              const double* wt, double& d2, double& r2, bool sums, const double* s) {
  if (sums)
    sweep<true>(cs, b, local_iterations, wn, wt, s, d2, r2);
  else
    sweep<false>(cs, b, local_iterations, wn, wt, s, d2, r2);
}

double contact_residual(const std::vector<Contact>& cs, const Body* b, double rho, double qnorm,
                        const double* qn, const double* qt) {
  double se = 0, sc = 0, su = 0, sr = 0;
  for (std::size_t a = 0; a < cs.size(); ++a) {
    const Contact& c = cs[a];
    const Body& bi = b[c.i];
    const Body& bj = b[c.j];
    const double tx = -c.ny, ty = c.nx;
    const double dvx = bj.vx - bi.vx, dvy = bj.vy - bi.vy;
    const double un = dvx * c.nx + dvy * c.ny + c.shift;
    const double ut = dvx * tx + dvy * ty - c.rj * bj.w - c.ri * bi.w;
    double pn, pt;
    project_cone(c.rn - rho * (un + c.mu * std::fabs(ut)), c.rt - rho * ut, c.mu, pn, pt);
    const double en = (c.rn - pn) / rho, et = (c.rt - pt) / rho;
    se += en * en + et * et;
    if (un < 0) sc += un * un;
    su += (un - c.shift) * (un - c.shift) + ut * ut;
    const double wn = un - qn[a], wt = ut - qt[a];  // (W r)_a
    sr += wn * wn + wt * wt;
  }
  double scale = std::max({qnorm, std::sqrt(su), std::sqrt(sr)});
  if (scale == 0) return 0;
  return std::max(std::sqrt(se), std::sqrt(sc)) / scale;
}

namespace {
constexpr double kJamResidual = 1e-3;
constexpr int kOuter = 40;  // sweeps per update of the frozen shifts (measured: 0.83 a round)

// Squared W-norms: of the velocity change since `prev`, and of v - v_free.
void w_norms(const Body* b, const Body* prev, std::size_t nb, const BodyMetric& m, double& dch,
             double& tot) {
  double a = 0, t = 0;
  for (std::size_t k = 0; k < nb; ++k) {
    const double dx = b[k].vx - prev[k].vx, dy = b[k].vy - prev[k].vy, dw = b[k].w - prev[k].w;
    a += m.mx[k] * dx * dx + m.my[k] * dy * dy + m.mI[k] * dw * dw;
    const double fx = b[k].vx - m.free[k].vx, fy = b[k].vy - m.free[k].vy,
                 fw = b[k].w - m.free[k].w;
    t += m.mx[k] * fx * fx + m.my[k] * fy * fy + m.mI[k] * fw * fw;
  }
  dch = a;
  tot = t;
}
}  // namespace

namespace {
// The paper's order: the contact table itself, by grain id then partner (Jean & Moreau).
struct TableSpace {
  std::vector<Contact>& c;
  Body* b;
  std::size_t nb;
  const SolveOptions& o;
  std::vector<Body> prev{};
  TableImpulses imp{c, b};
  std::vector<double> sfix{};
  bool frozen = false;
  const double* weights() { return o.wn; }
  void sweep(bool sums, double& d2, double& r2) {
    gs_sweep(c, b, o.local_iterations, o.wn, o.wt, d2, r2, sums, frozen ? sfix.data() : nullptr);
  }
  std::vector<Body> kept_b{};
  std::vector<std::pair<double, double>> kept_r{};
  void keep() {
    kept_b.assign(b, b + nb);
    kept_r.resize(c.size());
    for (std::size_t a = 0; a < c.size(); ++a) kept_r[a] = {c[a].rn, c[a].rt};
  }
  void restore() {
    std::copy(kept_b.begin(), kept_b.end(), b);
    for (std::size_t a = 0; a < c.size(); ++a) std::tie(c[a].rn, c[a].rt) = kept_r[a];
  }
  void freeze() {
    sfix.resize(c.size());
    for (std::size_t a = 0; a < c.size(); ++a) {
      const Contact& k = c[a];
      const Body& I = b[k.i];
      const Body& J = b[k.j];
      const double ut = (J.vx - I.vx) * -k.ny + (J.vy - I.vy) * k.nx - k.rj * J.w - k.ri * I.w;
      sfix[a] = k.mu * std::fabs(ut);
    }
    frozen = true;
  }
  double residual() const { return contact_residual(c, b, o.rho, o.qnorm, o.qn, o.qt); }
  void save() { prev.assign(b, b + nb); }
  void norms(const BodyMetric& m, double& dch, double& tot) const {
    w_norms(b, prev.data(), nb, m, dch, tot);
  }
  void finish() {}
};

// The coloured order (contact_view.hpp): the same contacts, colour after colour, in SIMD
// lanes and threads; written back to the table and the bodies at the end.
struct ViewSpace {
  std::vector<Contact>& c;
  Body* b;
  ContactView& v;
  const SolveOptions& o;
  std::vector<BodyVel> prev{};
  ViewImpulses imp{v, o.team, o.isa};
  std::vector<double> wslot{};  // W_nn per slot, contiguous (Anderson's weights)
  const double* weights() {
    wslot.resize(v.slots);
    for (std::size_t k = 0; k < v.slots; ++k) wslot[k] = v.wn(k);
    return wslot.data();
  }
  bool frozen = false;
  void freeze() {
    freeze_view(v);
    frozen = true;
  }
  std::vector<BodyVel> kept_v{};
  std::vector<std::pair<double, double>> kept_r{};
  void keep() {
    kept_v = v.v;
    kept_r.resize(v.slots);
    for (std::size_t s = 0; s < v.slots; ++s) kept_r[s] = {v.rn(s), v.rt(s)};
  }
  void restore() {
    v.v = kept_v;
    for (std::size_t s = 0; s < v.slots; ++s) std::tie(v.rn(s), v.rt(s)) = kept_r[s];
  }
  void sweep(bool sums, double& d2, double& r2) {
    SweepSums ss;
    sweep_view(v, sums, ss, o.isa, o.team, frozen);
    d2 = ss.d2;
    r2 = ss.r2;
  }
  double residual() const { return view_residual(v, o.rho, o.qnorm, o.isa); }
  void save() { prev.assign(v.v.begin(), v.v.begin() + v.bodies); }
  void norms(const BodyMetric& m, double& dch, double& tot) const {
    double a = 0, t = 0;
    for (std::size_t k = 0; k < v.bodies; ++k) {
      const BodyVel& x = v.v[k];
      const double dx = x.vx - prev[k].vx, dy = x.vy - prev[k].vy, dw = x.w - prev[k].w;
      a += m.mx[k] * dx * dx + m.my[k] * dy * dy + m.mI[k] * dw * dw;
      const double fx = x.vx - m.free[k].vx, fy = x.vy - m.free[k].vy, fw = x.w - m.free[k].w;
      t += m.mx[k] * fx * fx + m.my[k] * fy * fy + m.mI[k] * fw * fw;
    }
    dch = a;
    tot = t;
  }
  void finish() { v.write_back(c, b); }
};

template <class Space>
SolveResult solve(Space& sp, const BodyMetric& metric, const SolveOptions& o) {
  SolveResult res;
  const int half = std::max(1, o.max_iterations / 2);
  // Jam detection: every `window` sweeps, the residual and ||r|| are compared with the
  // previous windows. An infeasible problem (a rigid jam under an imposed velocity)
  // keeps a large residual (a constraint violated by a fraction of the imposed
  // velocity) while the impulses grow linearly with the sweeps along a self-stress
  // (H^T d = 0: forces that cancel on every grain, so the velocities do not move).
  // A slow but well-posed solve has a small or falling residual and shrinking increments.
  const int window = o.fixed_sweeps ? 0 : o.jam_window;
  double res_prev = -1, imp_prev = -1, imp_prev2 = -1;
  std::vector<double> seen;  // residuals at the plateau checks
  int frozen_at = 0;
  double frozen_residual = 0;
  bool thawed = false;  // the frozen sweeps ran away once: live to the end
  Anderson aa;
  if (o.anderson > 0 && sp.weights()) aa.start(o.anderson, sp.imp, sp.weights());
  auto done = [&](SolveResult r) {
    sp.finish();
    return r;
  };
  for (int k = 1; k <= o.max_iterations; ++k) {
    double d2, r2;
    // The last sweep's result, accelerated, is where this sweep starts (after its checks).
    if (k > 1 && aa.on() && (k - 1) % Anderson::kPeriod == 0) aa.step(sp.imp);
    // The change is measured on the first sweep and then every 4th: it costs a pass over
    // the bodies, and a converging solve takes many sweeps anyway.
    // The last sweep too, so that the verdict at the cap describes the returned state.
    const bool measure =
        !o.fixed_sweeps && (k == 1 || k % 4 == 0 || k == o.max_iterations);
    const bool jam_check = window > 0 && k % window == 0;
    const bool plateau_check = !res.frozen && !thawed && o.plateau_window > 0 && !o.fixed_sweeps &&
                               k % o.plateau_window == 0;
    // Frozen: s is updated from the iterate every kOuter sweeps (the outer fixed point).
    if (res.frozen && (k - frozen_at) % kOuter == 0) {
      // With a stale s the frozen problem can be unbounded (a self-stress d in the
      // cones with (q + s).d < 0): impulses run away. Back to the state at the freeze,
      // live again, and the rest for Newton.
      const double rr = sp.residual();
      if (!std::isfinite(rr) || rr > 10.0 * frozen_residual) {
        sp.restore();
        sp.frozen = res.frozen = false;
        thawed = true;
        if (aa.on()) aa.start(o.anderson, sp.imp, sp.weights());
      } else {
        sp.freeze();
      }
    }
    // The sums |dr|^2, |r|^2 (NaN check, impulse growth) are taken on the sweeps that
    // look at them; a NaN stays a NaN until then.
    const bool sums = measure || jam_check || plateau_check || k == half || k == o.max_iterations;
    if (measure) sp.save();
    sp.sweep(sums, d2, r2);
    res.iterations = k;
    if (k == o.slow_after && o.on_slow) o.on_slow();
    if (!sums) continue;
    if ((!std::isfinite(d2) || !std::isfinite(r2)) && res.frozen) {
      sp.restore();  // the frozen problem ran away (see above)
      sp.frozen = res.frozen = false;
      thawed = true;
      if (aa.on()) aa.start(o.anderson, sp.imp, sp.weights());
      continue;
    }
    if (!std::isfinite(d2) || !std::isfinite(r2)) {
      res.finite = false;
      res.change = res.residual = NAN;
      return done(res);
    }
    if (k == half) res.impulse_half = std::sqrt(r2);
    res.impulse_end = std::sqrt(r2);
    if (plateau_check) {
      seen.push_back(sp.residual());
      const std::size_t n = seen.size();
      if (n >= 16) {
        const double recent = *std::min_element(seen.end() - 8, seen.end());
        const double before = *std::min_element(seen.end() - 16, seen.end() - 8);
        if (recent > 0.8 * before && seen.back() > o.tolerance) {
          sp.keep();
          frozen_residual = seen.back();
          sp.freeze();
          res.frozen = true;
          frozen_at = k;
          if (aa.on()) aa.start(o.anderson, sp.imp, sp.weights());
        }
      }
    }
    if (jam_check) {
      const double rr = sp.residual(), imp = std::sqrt(r2);
      if (res_prev >= 0 && imp_prev2 >= 0 && rr > kJamResidual && rr > 0.9 * res_prev &&
          imp - imp_prev > 0 &&
          imp - imp_prev > 0.9 * (imp_prev - imp_prev2)) {
        res.residual = rr;
        res.jammed = true;
        return done(res);
      }
      imp_prev2 = imp_prev;
      imp_prev = imp;
      res_prev = rr;
    }
    if (!measure) continue;
    double dw, tw;
    sp.norms(metric, dw, tw);
    res.change = tw > 0 ? std::sqrt(dw / tw) : (dw > 0 ? INFINITY : 0.0);
    if (o.trace)
      std::fprintf(stderr, "sweep %d change %.3e residual %.3e |r| %.6e |r|_W %.6e dr %.3e\n", k,
                   res.change, sp.residual(), std::sqrt(r2), std::sqrt(tw), std::sqrt(d2 / r2));
    // The residual costs one more pass: check it only once the impulses have settled.
    if (res.change <= o.tolerance) {
      res.residual = sp.residual();
      if (res.residual <= o.tolerance) {
        res.converged = true;
        return done(res);
      }
    }
  }
  if (!o.fixed_sweeps) {
    res.residual = sp.residual();
    res.converged = res.change <= o.tolerance && res.residual <= o.tolerance;
    if (!std::isfinite(res.residual)) res.finite = false;
  }
  return done(res);
}
}  // namespace

SolveResult gauss_seidel(std::vector<Contact>& c, Body* b, std::size_t nb,
                         const BodyMetric& metric, const SolveOptions& o) {
  if (c.empty()) {
    SolveResult res;
    res.converged = true;
    return res;
  }
  if (o.order == SolveOrder::Sequential) {
    TableSpace sp{c, b, nb, o};
    return solve(sp, metric, o);
  }
  static thread_local ContactView view;
  view.build(c, b, nb, o.qn, o.qt, o.wn, o.wt, o.local_iterations);
  ViewSpace sp{c, b, view, o};
  return solve(sp, metric, o);
}

}  // namespace dem2d
