// The natural map of one contact's law and an element of its generalised Jacobian
// (Alart & Curnier 1991; here with the bipotential's modified velocity, De Saxce & Feng
// 1991, so that the law is the cone complementarity r in K, u^ in K*, r.u^ = 0):
//     Phi(r) = r - P_K(z),   z = r - rho u^(u),   u^ = (u_n + mu |u_t|, u_t),   u = W r + q.
// Its zeros do not depend on rho > 0 (Acary & Brogliato 2008, ch. 13). Differentiating,
//     dPhi = (I - P') dr + P' rho D du,   D = du^/du = [[1, mu sign(u_t)], [0, 1]],
// so the Jacobian in r is J = A + B W with A = I - P', B = rho P' D, where P' = dP_K/dz
// is 0 (separation: z in the polar cone), I (stick: z inside K), or the projector on the
// cone's edge e = (1, mu s) / sqrt(1 + mu^2), s = sign(z_t) (slip): P' = e e^T. On the
// kinks (u_t = 0, z on a regime boundary) any one-sided choice is an element of the
// generalised Jacobian, which is what semismooth Newton needs (Qi & Sun 1993).
// At a sticking contact D^-1 u^ = u, so the Newton step aims at u = 0 exactly, whatever
// sign(u_t) reads near 0.
#pragma once
#include <cmath>

#include "bipotential.hpp"

namespace dem2d {

struct NaturalMapRow {
  double phi[2];  // Phi_a, impulse units
  double A[4];    // I - P', row-major
  double B[4];    // rho P' D, row-major
  Regime regime;
};

inline NaturalMapRow natural_map(double rn, double rt, double un, double ut, double mu,
                                 double rho) {
  NaturalMapRow m;
  const double su = ut > 0 ? 1.0 : (ut < 0 ? -1.0 : 0.0);
  const double zn = rn - rho * (un + mu * std::fabs(ut)), zt = rt - rho * ut;
  double pn, pt;
  m.regime = project_cone(zn, zt, mu, pn, pt);
  m.phi[0] = rn - pn;
  m.phi[1] = rt - pt;
  double P[4] = {0, 0, 0, 0};
  if (m.regime == Regime::Stick) {
    P[0] = P[3] = 1.0;
  } else if (m.regime == Regime::Slip) {
    const double s = std::copysign(1.0, zt), k = 1.0 / (1.0 + mu * mu);
    P[0] = k;
    P[1] = P[2] = k * mu * s;
    P[3] = k * mu * mu;
  }
  for (int e = 0; e < 4; ++e) m.A[e] = (e == 0 || e == 3 ? 1.0 : 0.0) - P[e];
  // P' D: D's second column is (mu su, 1).
  m.B[0] = rho * P[0];
  m.B[1] = rho * (P[0] * mu * su + P[1]);
  m.B[2] = rho * P[2];
  m.B[3] = rho * (P[2] * mu * su + P[3]);
  return m;
}

}  // namespace dem2d
