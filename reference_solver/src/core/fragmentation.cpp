#include "fragmentation.hpp"

#include <cmath>

#include "coulomb_mohr.hpp"
#include "stress.hpp"

namespace dem2d {

Breakage break_grain(World& w, std::size_t i, double phi1, const FragmentationParams& p,
                     std::vector<char>& keep) {
  Breakage b;
  b.id = w.id[i];
  b.x = w.x[i];
  b.y = w.y[i];
  b.radius = w.r[i];
  b.generation = w.generation[i];
  principal(w.sxx[i], w.syy[i], w.sxy[i], b.s1, b.s2, b.angle);
  b.angle = b.angle > 0 ? b.angle - M_PI / 2 : b.angle + M_PI / 2;  // s2 direction
  const double a = w.r[i];
  const double e1x = std::cos(phi1), e1y = std::sin(phi1);
  const double e2x = -e1y, e2y = e1x;
  double area = 0;
  for (auto& f : p.pattern) area += f.r * f.r;
  const double rho = p.conserve_mass ? w.rho[i] / area : w.rho[i];
  const Body parent = w.body[i];
  const double cx = w.x[i], cy = w.y[i];
  const std::int64_t pid = w.id[i];
  const int gen = w.generation[i] + 1;
  for (auto& f : p.pattern) {
    const double dx = a * (f.x * e1x + f.y * e2x), dy = a * (f.x * e1y + f.y * e2y);
    const std::int64_t fid = w.next_id;
    // Rigid velocity field of the parent at the fragment's centre.
    w.add_grain(fid, pid, gen, cx + dx, cy + dy, a * f.r, rho, parent.vx - parent.w * dy,
                parent.vy + parent.w * dx, parent.w);
    keep.push_back(1);
    b.fragments.push_back(fid);
  }
  keep[i] = 0;
  return b;
}

std::vector<Breakage> fragment(World& w, const FragmentationParams& p) {
  std::vector<Breakage> out;
  if (!p.enabled) return out;
  const std::size_t n = w.n();
  std::vector<char> keep(n, 1);
  std::vector<std::size_t> failing;
  for (std::size_t i = 0; i < n; ++i) {
    if (p.max_generation > 0 && w.generation[i] >= p.max_generation) continue;
    if (w.r[i] < p.min_radius) continue;
    double s1, s2, phi1;
    principal(w.sxx[i], w.syy[i], w.sxy[i], s1, s2, phi1);
    if (coulomb_mohr_fails(s1, s2, p.sigma_t, p.sigma_c)) failing.push_back(i);
  }
  if (failing.empty()) return out;
  Body piston = w.wall(kPiston);
  w.body.resize(n);  // walls are rebuilt after the batch
  for (std::size_t i : failing) {
    double s1, s2, phi1;
    principal(w.sxx[i], w.syy[i], w.sxy[i], s1, s2, phi1);
    out.push_back(break_grain(w, i, phi1, p, keep));
    ++w.broken;
  }
  w.body.resize(w.n(), Body{0, 0, 0, 0, 0, 0});
  w.body.resize(w.n() + kWalls, Body{0, 0, 0, 0, 0, 0});
  w.body[w.n() + kPiston] = piston;
  w.keep(keep);
  return out;
}

}  // namespace dem2d
