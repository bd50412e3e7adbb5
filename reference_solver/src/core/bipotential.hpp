// The local contact law through the bipotential of de Saxce and Feng (1991), in [n, t]:
// modified velocity u^ = (u_n + mu |u_t|, u_t); predictor tau = r - gamma u^;
// corrector r = proj(tau, K_mu), K_mu = {r_n >= 0, |r_t| <= mu r_n}.
// A fixed point is exactly the Signorini-Coulomb law (separation, stick or slip).
#pragma once
#include <cmath>

namespace dem2d {

enum class Regime { Separation, Stick, Slip };

// Euclidean projection on the Coulomb cone K_mu.
inline Regime project_cone(double tn, double tt, double mu, double& rn, double& rt) {
  double at = std::fabs(tt);
  if (mu * at <= -tn) {  // in the polar cone: separation
    rn = 0.0;
    rt = 0.0;
    return Regime::Separation;
  }
  if (at <= mu * tn) {  // inside the cone: stick
    rn = tn;
    rt = tt;
    return Regime::Stick;
  }
  rn = (tn + mu * at) / (1.0 + mu * mu);  // onto the boundary: slip
  rt = std::copysign(mu * rn, tt);
  return Regime::Slip;
}

// One predictor-corrector step of the bipotential method for velocity u = (un, ut).
// (A branch-free variant, computing the three regimes and selecting, measured slower:
// 26 instead of 15 ns per contact on a sticking packing, 31 instead of 26 on oedometer32.)
inline Regime bipotential_step(double un, double ut, double mu, double gamma, double& rn,
                               double& rt) {
  const double tn = rn - gamma * (un + mu * std::fabs(ut));
  const double tt = rt - gamma * ut;
  return project_cone(tn, tt, mu, rn, rt);
}

// The same step with the normal shift mu |u_t| frozen at s (a fixed point on s: the
// convex problem of associated friction with q_n + s, solved with s updated from the
// solution until it stops changing; Acary, Cadoux, Lemarechal & Malick 2011). Gauss-Seidel
// on it converges where the live coupling makes it circle (solve loop, gauss_seidel.cpp).
inline Regime bipotential_step_s(double un, double ut, double s, double mu, double gamma,
                                 double& rn, double& rt) {
  const double tn = rn - gamma * (un + s);
  const double tt = rt - gamma * ut;
  return project_cone(tn, tt, mu, rn, rt);
}

}  // namespace dem2d
