#include "contact_kernel.hpp"

#include <algorithm>
#include <cmath>

#include "bipotential.hpp"
#include "parallel.hpp"

namespace dem2d {

Isa best_isa() {
  static const Isa isa = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")
                             ? Isa::Avx512
                             : __builtin_cpu_supports("avx2") ? Isa::Avx2 : Isa::Scalar;
  return isa;
}

const char* isa_name(Isa i) {
  return i == Isa::Avx512 ? "avx512" : i == Isa::Avx2 ? "avx2" : "scalar";
}

// contact_kernel_avx2.cpp, contact_kernel_avx512.cpp: lanes [begin, end) of one colour (a
// multiple of kLanes).
void colour_avx2(ContactView& v, std::size_t begin, std::size_t end, bool sums, bool frozen,
                 double* gd, double* gr);
void colour_avx512(ContactView& v, std::size_t begin, std::size_t end, bool sums, bool frozen,
                   double* gd, double* gr);

namespace {

// One slot in the lanes' arithmetic (the AVX2 kernel does exactly this, 4 at a time).
inline void lane(LaneBlock& B, int l, BodyVel* vb, int L, bool frozen, double& d, double& r) {
  const std::size_t ii = B.oi[l] / sizeof(BodyVel), jj = B.oj[l] / sizeof(BodyVel);
  BodyVel I = vb[ii], J = vb[jj];
  const double nx = B.nx[l], ny = B.ny[l], tx = -ny, ty = nx;
  const double dvx = J.vx - I.vx, dvy = J.vy - I.vy;
  const double un = dvx * nx + dvy * ny + B.shift[l];
  const double ut = dvx * tx + dvy * ty - B.rj[l] * J.w - B.ri[l] * I.w + B.shift_t[l];
  const double mu = B.mu[l], g = B.gamma[l], wn = B.wn[l], wt = B.wt[l];
  const double rn0 = B.rn[l], rt0 = B.rt[l];
  double rn = rn0, rt = rt0;
  const double inv = B.inv[l];
  for (int k = 0; k < L; ++k) {
    const double uhn = k ? un + wn * (rn - rn0) : un, uht = k ? ut + wt * (rt - rt0) : ut;
    const double tn = rn - g * (uhn + (frozen ? B.sfix[l] : mu * std::fabs(uht)));
    const double tt = rt - g * uht;
    const double at = std::fabs(tt);
    const double rns = (tn + mu * at) * inv;
    const double rts = std::copysign(mu * rns, tt);
    const bool sep = mu * at <= -tn, stick = at <= mu * tn;
    rn = sep ? 0.0 : (stick ? tn : rns);
    rt = sep ? 0.0 : (stick ? tt : rts);
  }
  const double dn = rn - rn0, dt = rt - rt0;
  d = dn * dn + dt * dt;
  r = rn * rn + rt * rt;
  const double px = dn * nx - dt * ny, py = dn * ny + dt * nx;
  const double mi = B.imi[l], mj = B.imj[l];
  J.vx += mj * px;
  J.vy += mj * py;
  J.w -= B.iIj[l] * dt;
  I.vx -= mi * px;
  I.vy -= mi * py;
  I.w -= B.iIi[l] * dt;
  if (B.writes >> (4 + l) & 1) vb[jj] = J;
  if (B.writes >> l & 1) vb[ii] = I;
  B.rn[l] = rn;
  B.rt[l] = rt;
}

void colour_scalar(ContactView& v, std::size_t begin, std::size_t end, bool sums, bool frozen,
                   double* gd, double* gr) {
  for (std::size_t s = begin; s < end; s += kLanes) {
    double d[kLanes], r[kLanes];
    LaneBlock& B = v.blk[s / kLanes];
    for (int l = 0; l < kLanes; ++l)
      lane(B, l, v.v.data(), v.local_iterations, frozen, d[l], r[l]);
    if (sums) {
      gd[(s - begin) / kLanes] = (d[0] + d[1]) + (d[2] + d[3]);
      gr[(s - begin) / kLanes] = (r[0] + r[1]) + (r[2] + r[3]);
    }
  }
}

// An overflow slot: per-body inverse masses (the dynamic piston moves along y only).
inline void overflow_slot(ContactView& v, std::size_t s, bool frozen, double& d, double& r) {
  LaneBlock& B = v.blk[s / kLanes];
  const int l = static_cast<int>(s % kLanes);
  const std::size_t i = v.bi(s), j = v.bj(s);
  BodyVel& I = v.v[i];
  BodyVel& J = v.v[j];
  const double nx = B.nx[l], ny = B.ny[l], tx = -ny, ty = nx;
  const double dvx = J.vx - I.vx, dvy = J.vy - I.vy;
  const double un = dvx * nx + dvy * ny + B.shift[l];
  const double ut = dvx * tx + dvy * ty - B.rj[l] * J.w - B.ri[l] * I.w + B.shift_t[l];
  const double rn0 = B.rn[l], rt0 = B.rt[l];
  double rn = rn0, rt = rt0;
  for (int k = 0; k < v.local_iterations; ++k) {
    const double uhn = k ? un + B.wn[l] * (rn - rn0) : un;
    const double uht = k ? ut + B.wt[l] * (rt - rt0) : ut;
    if (frozen)
      bipotential_step_s(uhn, uht, B.sfix[l], B.mu[l], B.gamma[l], rn, rt);
    else
      bipotential_step(uhn, uht, B.mu[l], B.gamma[l], rn, rt);
  }
  const double dn = rn - rn0, dt = rt - rt0;
  d = dn * dn + dt * dt;
  r = rn * rn + rt * rt;
  const double px = dn * nx - dt * ny, py = dn * ny + dt * nx;
  if (j != v.bodies) {
    J.vx += v.bimx[j] * px;
    J.vy += v.bimy[j] * py;
    J.w -= v.biI[j] * B.rj[l] * dt;
  }
  I.vx -= v.bimx[i] * px;
  I.vy -= v.bimy[i] * py;
  I.w -= v.biI[i] * B.ri[l] * dt;
  B.rn[l] = rn;
  B.rt[l] = rt;
}

}  // namespace

void sweep_view(ContactView& v, bool sums, SweepSums& out, Isa isa, ThreadTeam* team,
                bool frozen) {
  const std::size_t groups = v.overflow_begin / kLanes;
  static thread_local std::vector<double> gd, gr;
  if (sums) {
    gd.resize(groups);
    gr.resize(groups);
  }
  auto colour = isa == Isa::Avx512 ? colour_avx512 : isa == Isa::Avx2 ? colour_avx2 : colour_scalar;
  const int T = team ? team->size() : 1;
  double* pd = gd.data();  // the caller's thread_local buffers, shared with the team
  double* pr = gr.data();
  auto member = [&](int k) {
    for (std::size_t c = 0; c < v.colours(); ++c) {
      const std::size_t b = v.colour_begin[c], e = v.colour_begin[c + 1];
      const std::size_t ng = (e - b) / kLanes;
      // member k takes groups [ng k / T, ng (k + 1) / T) of the colour
      const std::size_t g0 = ng * k / T, g1 = ng * (k + 1) / T;
      if (g1 > g0)
        colour(v, b + g0 * kLanes, b + g1 * kLanes, sums, frozen, pd + b / kLanes + g0,
               pr + b / kLanes + g0);
      if (T > 1) team->barrier();
    }
  };
  if (T > 1)
    team->run(member);
  else
    member(0);
  double d2 = 0, r2 = 0;
  if (sums)
    for (std::size_t g = 0; g < groups; ++g) {
      d2 += gd[g];
      r2 += gr[g];
    }
  for (std::size_t s = v.overflow_begin; s < v.slots; ++s) {
    double d, r;
    overflow_slot(v, s, frozen, d, r);
    d2 += d;
    r2 += r;
  }
  out.d2 = d2;
  out.r2 = r2;
}

void freeze_view(ContactView& v) {
  for (std::size_t s = 0; s < v.slots; ++s) {
    LaneBlock& B = v.blk[s / kLanes];
    const int l = static_cast<int>(s % kLanes);
    const BodyVel& I = v.v[v.bi(s)];
    const BodyVel& J = v.v[v.bj(s)];
    const double tx = -B.ny[l], ty = B.nx[l];
    const double dvx = J.vx - I.vx, dvy = J.vy - I.vy;
    const double ut = dvx * tx + dvy * ty - B.rj[l] * J.w - B.ri[l] * I.w + B.shift_t[l];
    B.sfix[l] = B.mu[l] * std::fabs(ut);
  }
}

// The four sums of view_residual over every slot, 4 at a time (contact_kernel_avx2.cpp).
void view_residual_sums_avx2(const ContactView& v, double rho, double& se, double& sc,
                             double& su, double& sr);

double view_residual(const ContactView& v, double rho, double qnorm, Isa isa) {
  double se = 0, sc = 0, su = 0, sr = 0;
  std::size_t s = 0;
  if (isa != Isa::Scalar) {
    view_residual_sums_avx2(v, rho, se, sc, su, sr);
    s = v.slots;
  }
  for (; s < v.slots; ++s) {
    const LaneBlock& B = v.blk[s / kLanes];
    const ColdBlock& C = v.cold[s / kLanes];
    const int l = static_cast<int>(s % kLanes);
    if (C.table[l] < 0) continue;
    const BodyVel& I = v.v[C.bi[l]];
    const BodyVel& J = v.v[C.bj[l]];
    const double nx = B.nx[l], ny = B.ny[l], tx = -ny, ty = nx;
    const double dvx = J.vx - I.vx, dvy = J.vy - I.vy;
    const double un = dvx * nx + dvy * ny + B.shift[l];
    const double ut = dvx * tx + dvy * ty - B.rj[l] * J.w - B.ri[l] * I.w + B.shift_t[l];
    double pn, pt;
    project_cone(B.rn[l] - rho * (un + B.mu[l] * std::fabs(ut)), B.rt[l] - rho * ut, B.mu[l], pn,
                 pt);
    const double en = (B.rn[l] - pn) / rho, et = (B.rt[l] - pt) / rho;
    se += en * en + et * et;
    if (un < 0) sc += un * un;
    // the physical velocity: without the gap shift (a folded wall's velocity stays in)
    const double un_phys = un - C.gshift[l];
    su += un_phys * un_phys + ut * ut;
    const double wn = un - C.qn[l], wt = ut - C.qt[l];
    sr += wn * wn + wt * wt;
  }
  const double scale = std::max({qnorm, std::sqrt(su), std::sqrt(sr)});
  if (scale == 0) return 0;
  return std::max(std::sqrt(se), std::sqrt(sc)) / scale;
}

}  // namespace dem2d
