#include "stress.hpp"

#include <algorithm>
#include <cmath>

namespace dem2d {

void grain_moment_sums(const World& w, const ContactTable& t, double h, double theta,
                       const std::vector<double>& w_begin, std::vector<Tensor2>& out) {
  const std::size_t n = w.n();
  out.assign(n, Tensor2{0, 0, 0, 0});
  const double inv_h = 1.0 / h;
  for (const Contact& c : t.c) {
    if (c.rn == 0 && c.rt == 0) continue;
    // Force on j: F = (rn n + rt t) / h; on i: -F.
    const double fx = (c.rn * c.nx - c.rt * c.ny) * inv_h;
    const double fy = (c.rn * c.ny + c.rt * c.nx) * inv_h;
    // Grain i: b = ri n, f = -F.
    Tensor2& si = out[c.i];
    const double bix = c.ri * c.nx, biy = c.ri * c.ny;
    si[0] -= bix * fx; si[1] -= bix * fy; si[2] -= biy * fx; si[3] -= biy * fy;
    if (static_cast<std::size_t>(c.j) < n) {  // grain j: b = -rj n, f = +F
      Tensor2& sj = out[c.j];
      const double bjx = -c.rj * c.nx, bjy = -c.rj * c.ny;
      sj[0] += bjx * fx; sj[1] += bjx * fy; sj[2] += bjy * fx; sj[3] += bjy * fy;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double om = w.body[i].w, om0 = w_begin.size() > i ? w_begin[i] : om;
    const double alpha = (om - om0) * inv_h;
    const double omt = (1.0 - theta) * om0 + theta * om;
    const double hi = 0.5 * w.I[i];
    out[i][1] -= alpha * hi;
    out[i][2] += alpha * hi;
    out[i][0] += omt * omt * hi;
    out[i][3] += omt * omt * hi;
  }
}

void grain_stresses(World& w, const std::vector<Tensor2>& sums) {
  for (std::size_t i = 0; i < w.n(); ++i) {
    const double v = M_PI * w.r[i] * w.r[i] * w.thickness;
    w.sxx[i] = sums[i][0] / v;
    w.syy[i] = sums[i][3] / v;
    w.sxy[i] = 0.5 * (sums[i][1] + sums[i][2]) / v;
  }
}

RevStress rev_stress(const World& w, const std::vector<Tensor2>& sums, double lo, double hi) {
  RevStress out;
  double top = 0;
  if (w.has_piston) {
    top = w.piston_y;
  } else {
    for (std::size_t i = 0; i < w.n(); ++i) top = std::max(top, w.y[i] + w.r[i]);
  }
  const double ylo = lo * top, yhi = hi * top;
  double sxx = 0, syy = 0, sxy = 0;
  long count = 0;
  for (std::size_t i = 0; i < w.n(); ++i) {
    if (w.y[i] < ylo || w.y[i] > yhi) continue;
    sxx += sums[i][0];
    syy += sums[i][3];
    sxy += 0.5 * (sums[i][1] + sums[i][2]);
    ++count;
  }
  const double v = w.width * (yhi - ylo) * w.thickness;
  if (count == 0 || !(v > 0)) return out;
  out.valid = true;
  out.sxx = sxx / v;
  out.syy = syy / v;
  out.sxy = sxy / v;
  return out;
}

void principal(double sxx, double syy, double sxy, double& s1, double& s2, double& phi1) {
  const double c = 0.5 * (sxx + syy);
  const double rad = std::hypot(0.5 * (sxx - syy), sxy);
  s1 = c + rad;
  s2 = c - rad;
  phi1 = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  if (phi1 <= -M_PI / 2) phi1 += M_PI;
}

}  // namespace dem2d
