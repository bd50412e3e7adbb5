// Order of a time step (Moreau-Jean theta-scheme, impulses as unknowns):
//  1. contact detection at q^n: cell grid -> contact table, warm start from the last step
//     by key; per contact the frame, lever arms, Delassus diagonal, gamma and the gap
//     shift max(g~, 0) / h, g~ = g + h(1-theta) u_n^n, that lets a predicted gap close.
//  2. free velocities v_free = v^n + h M^-1 f(t + theta h) (gravity, piston pressure).
//  3. q = local velocities at v_free; the warm-start impulses are applied to the bodies.
//  4. the contact solve, in stages, each from the last one's impulses:
//     a. Gauss-Seidel sweeps with the bipotential corrector (gauss_seidel.cpp), every
//        second one followed by an Anderson extrapolation (anderson.hpp), until the
//        relative impulse change and the normalised residual are below the tolerance;
//        on a plateau the friction shift mu|u_t| is frozen and updated every 40 sweeps;
//     b. what is left unconverged (cap or stall): semismooth Newton on the natural map,
//        warm then cold (newton.cpp); the cold try, which does not depend on the sweeps,
//        may have started beside them on a second thread (newton_speculation.hpp);
//     c. what Newton leaves, up to engine.reference.pivot_contacts contacts: the same law
//        as an LCP, solved by lexicographic Lemke (pivoting.cpp);
//     d. still unconverged under an imposed piston velocity: the LP certificate that the
//        normal problem has no solution (certificate.cpp) -> status infeasible.
//     An unconverged step is flagged; the caller does not fragment on it.
//  5. positions q^{n+1} = q^n + h((1 - theta) v^n + theta v^{n+1}), piston included.
//  6. penetration: the overlap of every table pair at q^{n+1}.
// The caller then computes grain stresses (stress.cpp), checks Coulomb-Mohr and
// fragments (fragmentation.cpp), and writes output.
//
// Penetration stays bounded because a contact is active from a positive predicted gap
// and the Signorini condition acts on u~_n = u_n^{n+1} + max(g~, 0)/h >= 0: a gap may
// close at most at the rate g~/h. Then g^{n+1} = g~ + h theta u_n >= (1 - theta) g~ >= 0,
// and at the next step g~' = g^{n+1} + h(1 - theta) u_n >= 0 too, so the (1 - theta) part
// of the theta-scheme, which the solve cannot control, never overlaps (with the bound
// g~/(h theta) it would, by up to h(1 - theta)|u_n|). An existing overlap (g~ <= 0) is
// held (u_n >= 0), not pushed out: no energy is injected and static forces stay exact.
// A converged step thus creates no overlap beyond the linearisation of the normal (second
// order in h, opening for convex discs) and the tolerance; unconverged steps (a jam) can,
// and the history's penetration column shows it.
#include "stepper.hpp"

#include "fc2d.hpp"
#include "newton.hpp"
#include "newton_speculation.hpp"
#include "parallel.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>

namespace dem2d {

namespace {
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

Stepper::Stepper(World& w, const StepParams& p) : w_(w), p_(p) {}
Stepper::~Stepper() = default;

// The step, stage by stage (the order above, as code).
StepInfo Stepper::step(double t, bool timing) {
  StepInfo info;
  const double t0 = timing ? now() : 0;
  stiffen_press();
  detect(info);             // 1
  const double t1 = timing ? now() : 0;
  free_velocities(t);       // 2
  local_velocities(info);   // 3
  solve(info);              // 4
  const double t2 = timing ? now() : 0;
  info.t_detect = t1 - t0;
  info.t_solve = t2 - t1;
  if (!info.solve.finite) return info;
  integrate();              // 5
  info.penetration = penetration();  // 6
  if (timing) info.t_integrate = now() - t2;
  return info;
}

// The press's spring, integrated with the same theta-scheme, stiffens the piston's
// mass: M^ = M + theta^2 h^2 k (see free_velocities); the local blocks must see it.
void Stepper::stiffen_press() {
  const double h = p_.dt, theta = p_.theta;
  if (w_.has_piston && w_.press)
    w_.body[w_.n() + kPiston].imy =
        1.0 / (w_.piston_mass + theta * theta * h * h * w_.press_stiffness);
}

// 1. Detection at q^n, then each contact's Delassus block, gamma and gap shift. The
// reach covers what the fastest pair can close in a step.
void Stepper::detect(StepInfo& info) {
  const double h = p_.dt, theta = p_.theta;
  const std::size_t n = w_.n();
  Body* b = w_.body.data();
  double vmax = 0;
  for (std::size_t i = 0; i < n; ++i)
    vmax = std::max(vmax, std::hypot(b[i].vx, b[i].vy));
  double g = std::hypot(w_.gx, w_.gy);
  double rmax = n ? *std::max_element(w_.r.begin(), w_.r.end()) : 0;
  double reach = std::min(2.0 * h * (2.0 * vmax + std::fabs(w_.wall(kPiston).vy) + h * g),
                          2.0 * rmax);
  std::swap(old_, table_);
  info.detect = detect_contacts(w_, p_.alert, reach, grid_, old_, table_);
  auto& cs = table_.c;

  vx0_.resize(n + kWalls);
  vy0_.resize(n + kWalls);
  w0_.resize(n + kWalls);
  for (std::size_t k = 0; k < n + kWalls; ++k) {
    vx0_[k] = b[k].vx;
    vy0_[k] = b[k].vy;
    w0_[k] = b[k].w;
  }
  double wsum = 0;
  table_.wn.resize(cs.size());
  table_.wt.resize(cs.size());
  for (std::size_t a = 0; a < cs.size(); ++a) {
    Contact& c = cs[a];
    const Body& bi = b[c.i];
    const Body& bj = b[c.j];
    const double tx = -c.ny, ty = c.nx;
    // Local Delassus block of a disc pair: W_nn = sum m^-1 (n.n), W_tt = sum m^-1 + l^2/I.
    const double wn = bi.imx * c.nx * c.nx + bi.imy * c.ny * c.ny + bj.imx * c.nx * c.nx +
                      bj.imy * c.ny * c.ny;
    table_.wn[a] = wn;
    table_.wt[a] = bi.imx * tx * tx + bi.imy * ty * ty + bj.imx * tx * tx + bj.imy * ty * ty +
                   c.ri * c.ri * bi.iI + c.rj * c.rj * bj.iI;
    c.gamma = p_.gamma / wn;
    wsum += wn;
    const double un0 = (bj.vx - bi.vx) * c.nx + (bj.vy - bi.vy) * c.ny;
    const double gt = table_.gap[a] + h * (1.0 - theta) * un0;
    c.shift = std::max(gt, 0.0) / h;
  }
  wref_ = cs.empty() ? 1.0 : wsum / static_cast<double>(cs.size());
}

// 2. Free velocities v_free = v^n + h M^-1 f(t + theta h).
void Stepper::free_velocities(double t) {
  const double h = p_.dt, theta = p_.theta;
  const std::size_t n = w_.n();
  Body* b = w_.body.data();
  for (std::size_t i = 0; i < n; ++i) {
    b[i].vx += h * w_.gx;
    b[i].vy += h * w_.gy;
  }
  if (w_.has_piston && w_.pressure_piston) {
    const double p = w_.pressure0 + w_.pressure_rate * (t + theta * h);
    b[n + kPiston].vy += h * (w_.gy - p * w_.width * w_.thickness / w_.piston_mass);
  }
  if (w_.has_piston && w_.press) {
    // M (v+ - v) = h [(1 - theta) F^n + theta F^{n+1}] + R, F = k (y_c - y), and
    // y^{n+1} = y^n + h ((1 - theta) v + theta v+): the theta part of F^{n+1} is
    // -k theta h v+ (theta h), moved to the left as M^ = M + theta^2 h^2 k. Unconditionally
    // stable for any k (LMGC90 and Siconos treat linear elements so).
    Body& pb = b[n + kPiston];
    const double k = w_.press_stiffness, m = w_.piston_mass;
    const double f0 = k * (w_.crosshead_y(t) - w_.piston_y);
    const double yc1 = w_.crosshead_y(t + h);
    pb.vy = (m * pb.vy + h * ((1.0 - theta) * f0 +
                              theta * k * (yc1 - w_.piston_y - h * (1.0 - theta) * pb.vy))) *
            pb.imy;
  }
}

// 3. Free local velocities q (with the gap shift), the body metric, then the warm start.
void Stepper::local_velocities(StepInfo& info) {
  const std::size_t n = w_.n();
  Body* b = w_.body.data();
  auto& cs = table_.c;
  table_.qn.resize(cs.size());
  table_.qt.resize(cs.size());
  double q2 = 0;
  for (std::size_t a = 0; a < cs.size(); ++a) {
    const Contact& c = cs[a];
    const Body& bi = b[c.i];
    const Body& bj = b[c.j];
    const double dvx = bj.vx - bi.vx, dvy = bj.vy - bi.vy;
    table_.qn[a] = dvx * c.nx + dvy * c.ny + c.shift;
    table_.qt[a] = -dvx * c.ny + dvy * c.nx - c.rj * bj.w - c.ri * bi.w;
    // The scale of the residual uses the physical free velocity (without the gap shift:
    // a pair 0.1 mm apart would otherwise count as closing at 10 m/s).
    const double qn0 = table_.qn[a] - c.shift;
    q2 += qn0 * qn0 + table_.qt[a] * table_.qt[a];
  }
  info.qnorm = std::sqrt(q2);
  const std::size_t nb = n + kWalls;
  metric_.free.assign(b, b + nb);
  metric_.mx.resize(nb);
  metric_.my.resize(nb);
  metric_.mI.resize(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    metric_.mx[k] = b[k].imx > 0 ? 1.0 / b[k].imx : 0.0;
    metric_.my[k] = b[k].imy > 0 ? 1.0 / b[k].imy : 0.0;
    metric_.mI[k] = b[k].iI > 0 ? 1.0 / b[k].iI : 0.0;
  }
  if (!dump_path_.empty()) {
    write_fc2d(dump_path_, w_, table_, wref_);
    dump_path_.clear();
  }
  for (const Contact& c : cs)
    if (c.rn != 0 || c.rt != 0) push_impulse(c, b, c.rn, c.rt);
}

// 4. The contact solve in stages: Gauss-Seidel, then Newton on what it leaves
// unconverged, then Lemke on what Newton leaves, then under an imposed velocity the LP
// certificate.
void Stepper::solve(StepInfo& info) {
  const std::size_t n = w_.n(), nb = n + kWalls;
  Body* b = w_.body.data();
  auto& cs = table_.c;
  SolveOptions o;
  o.tolerance = p_.tolerance;
  o.max_iterations = p_.max_iterations;
  o.local_iterations = p_.local_iterations;
  o.rho = 1.0 / wref_;
  o.qnorm = info.qnorm;
  o.qn = table_.qn.data();
  o.qt = table_.qt.data();
  o.wn = table_.wn.data();
  o.wt = table_.wt.data();
  o.fixed_sweeps = p_.fixed_sweeps;
  o.anderson = p_.anderson;
  // A jam needs an imposed velocity: only a velocity-driven piston in contact can make the
  // problem infeasible. Elsewhere (force-driven, fixed walls) a stagnating solve is slow,
  // not impossible, and runs to the cap (a collapse can look like a jam for a while).
  bool kinematic = false;
  if (w_.has_piston && !w_.dynamic_piston())
    for (const Contact& c : cs) kinematic = kinematic || c.j == static_cast<int>(n) + kPiston;
  o.jam_window = kinematic ? p_.jam_window : 0;
  o.plateau_window = kinematic ? 0 : p_.jam_window;  // a stall without a jam: restart cold
  o.trace = std::getenv("DEM2D_TRACE") != nullptr;
  o.order = p_.order;
  o.isa = std::min(p_.max_isa, best_isa());
  if (p_.order == SolveOrder::Coloured) {
    // 0 is one thread: two cost more than they give on the study's few hundred contacts
    // (a barrier per colour and sweep); 1.2x on 9e4 (schema, threads).
    const int want = p_.threads > 0 ? p_.threads : 1;
    if (want > 1 && (!team_ || team_->size() != want)) team_ = std::make_unique<ThreadTeam>(want);
    o.team = want > 1 ? team_.get() : nullptr;
  }
  NewtonOptions no = newton_options(o);
  no.max_iterations = p_.newton_iterations;
  // Newton's cold try ahead, on a second core while this one sweeps (off when the sweep
  // has a team, on one core, or when tracing: the trace must come in order).
  const bool newton = p_.newton_iterations > 0 && !p_.fixed_sweeps;
  const bool ahead = newton && p_.cold_try_after > 0 && !o.team && !o.trace &&
                     no.stall_window == 0 && thread_budget() >= 2;
  if (ahead) {
    if (!ahead_) ahead_ = std::make_unique<ColdTryAhead>();
    o.slow_after = p_.cold_try_after;
    o.on_slow = [&] { info.cold_ahead_started = ahead_->start(cs, b, nb, metric_, no); };
  }
  // a. Gauss-Seidel with the bipotential (gauss_seidel.cpp).
  info.solve = gauss_seidel(cs, b, nb, metric_, o);
  info.gs_converged = info.solve.converged;
  // b. What Gauss-Seidel leaves unconverged, semismooth Newton finishes (newton.hpp),
  // from its iterate. Fixed sweeps (bench-step --sweeps) time the sweeps alone: neither
  // this stage nor the certificate runs.
  if (info.solve.finite && !info.solve.converged && newton) {
    const double tn0 = now();
    ColdTryFn cold;
    if (info.cold_ahead_started)
      cold = [&](int first) {
        NewtonTry t = ahead_->take(first);
        info.cold_ahead_used = !t.r.empty();
        return t;
      };
    info.newton = newton_solve(cs, b, nb, metric_, no, cold);
    if (info.newton.finite && !info.newton.converged) {
      // A second try, cold, with the natural map's rho halved: each converges steps the
      // other does not (measured on oedometer32's hard steps).
      const NewtonResult first = info.newton;
      apply_impulses(cs, b, nb, metric_, std::vector<double>(2 * cs.size(), 0.0));
      no.gamma = 0.5;
      info.newton = newton_solve(cs, b, nb, metric_, no);
      info.newton.iterations += first.iterations;
      info.newton.factorizations += first.factorizations;
      info.newton.restarts += first.restarts + 1;
    }
    info.newton_ran = true;
    info.t_newton = now() - tn0;
    if (!info.newton.finite) info.solve.finite = false;
    if (info.newton.converged) {
      info.solve.converged = true;
      info.solve.jammed = false;
      info.solve.residual = info.newton.residual;
    }
  }
  if (ahead_) ahead_->cancel();  // not taken: Gauss-Seidel or the warm try converged
  // c. Where Newton stops short (a residual floor of 2-4e-5 on hard steps, measured), a
  // pivoting method ends exactly; dense, so only up to pivot_contacts loaded contacts.
  if (info.solve.finite && !info.solve.converged && info.newton_ran && p_.pivot_contacts > 0) {
    info.pivot = pivot_solve(cs, b, nb, metric_, newton_options(o), p_.pivot_contacts);
    info.pivot_ran = true;
    if (info.pivot.converged) {
      info.solve.converged = true;
      info.solve.jammed = false;
      info.solve.residual = info.pivot.residual;
    }
  }
  // d. Under an imposed velocity, an LP proves when there is nothing to converge to
  // (certificate.hpp).
  if (info.solve.finite && !info.solve.converged && kinematic && !p_.fixed_sweeps) {
    info.certificate = normal_infeasibility(cs, metric_.free.data(), nb);
    info.certificate_ran = true;
  }
}

// 5. Positions q^{n+1} = q^n + h((1 - theta) v^n + theta v^{n+1}), the piston included.
void Stepper::integrate() {
  const double h = p_.dt, theta = p_.theta;
  const std::size_t n = w_.n();
  const Body* b = w_.body.data();
  for (std::size_t i = 0; i < n; ++i) {
    w_.x[i] += h * ((1.0 - theta) * vx0_[i] + theta * b[i].vx);
    w_.y[i] += h * ((1.0 - theta) * vy0_[i] + theta * b[i].vy);
  }
  if (w_.has_piston)
    w_.piston_y += h * ((1.0 - theta) * vy0_[n + kPiston] + theta * b[n + kPiston].vy);
}

// 6. The largest overlap at the end of the step, over the table's pairs.
double Stepper::penetration() const {
  const std::size_t n = w_.n();
  double pen = 0;
  for (const Contact& c : table_.c) {
    const std::size_t i = c.i;
    double gap;
    if (static_cast<std::size_t>(c.j) < n) {
      gap = std::hypot(w_.x[c.j] - w_.x[i], w_.y[c.j] - w_.y[i]) - w_.r[i] - w_.r[c.j];
    } else {
      switch (c.j - static_cast<int>(n)) {
        case kFloor: gap = w_.y[i] - w_.r[i]; break;
        case kLeft: gap = w_.x[i] - w_.r[i]; break;
        case kRight: gap = w_.width - w_.x[i] - w_.r[i]; break;
        default: gap = w_.piston_y - w_.y[i] - w_.r[i]; break;
      }
    }
    pen = std::max(pen, -gap);
  }
  return pen;
}

}  // namespace dem2d
