#include "world.hpp"

#include <cmath>

namespace dem2d {

void World::add_grain(std::int64_t gid, std::int64_t par, int gen, double x_, double y_,
                      double r_, double rho_, double vx, double vy, double w) {
  // Walls sit after the grains in `body`: drop them, append, finish_bodies() restores them.
  if (body.size() > n()) body.resize(n());
  id.push_back(gid);
  parent.push_back(par);
  generation.push_back(gen);
  x.push_back(x_);
  y.push_back(y_);
  r.push_back(r_);
  rho.push_back(rho_);
  double mass = rho_ * M_PI * r_ * r_ * thickness;  // disc of thickness T
  double inertia = 0.5 * mass * r_ * r_;            // m r^2 / 2
  m.push_back(mass);
  I.push_back(inertia);
  sxx.push_back(0);
  syy.push_back(0);
  sxy.push_back(0);
  body.push_back(Body{vx, vy, w, 1.0 / mass, 1.0 / mass, 1.0 / inertia});
  if (gid >= next_id) next_id = gid + 1;
}

void World::finish_bodies() {
  double pv = 0;
  if (body.size() == n() + kWalls) pv = body[n() + kPiston].vy;
  body.resize(n());
  for (int k = 0; k < kWalls; ++k) body.push_back(Body{0, 0, 0, 0, 0, 0});
  Body& p = body[n() + kPiston];
  if (has_piston) {
    p.vy = dynamic_piston() ? pv : -piston_speed;
    // One vertical DOF (the press's effective mass, with its spring, is set per step).
    if (dynamic_piston()) p.imy = 1.0 / piston_mass;
  }
}

void World::keep(const std::vector<char>& flag) {
  Body piston = body.size() == n() + kWalls ? body[n() + kPiston] : Body{0, 0, 0, 0, 0, 0};
  size_t k = 0;
  for (size_t i = 0; i < n(); ++i) {
    if (!flag[i]) continue;
    id[k] = id[i]; parent[k] = parent[i]; generation[k] = generation[i];
    x[k] = x[i]; y[k] = y[i]; r[k] = r[i]; rho[k] = rho[i]; m[k] = m[i]; I[k] = I[i];
    sxx[k] = sxx[i]; syy[k] = syy[i]; sxy[k] = sxy[i]; body[k] = body[i];
    ++k;
  }
  for (auto* v : {&id, &parent}) v->resize(k);
  generation.resize(k);
  for (auto* v : {&x, &y, &r, &rho, &m, &I, &sxx, &syy, &sxy}) v->resize(k);
  body.resize(k);
  body.push_back(Body{0, 0, 0, 0, 0, 0});
  body.resize(k + kWalls, Body{0, 0, 0, 0, 0, 0});
  body[k + kPiston] = piston;
}

double World::mass() const {
  double s = 0;
  for (double v : m) s += v;
  return s;
}

double World::kinetic_energy() const {
  double e = 0;
  for (size_t i = 0; i < n(); ++i) {
    const Body& b = body[i];
    e += 0.5 * m[i] * (b.vx * b.vx + b.vy * b.vy) + 0.5 * I[i] * b.w * b.w;
  }
  return e;
}

}  // namespace dem2d
