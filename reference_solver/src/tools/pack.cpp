#include "pack.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numeric>
#include <stdexcept>

#include "grains_csv.hpp"
#include "grid.hpp"
#include "pyfmt.hpp"
#include "rng.hpp"
#include "run.hpp"
#include "simulation.hpp"

namespace dem2d {

namespace {

// Random sequential addition in [0, width] x [0, height]: each disc at a uniform random
// place that keeps a clearance of 1 % of the radii to the others and to the walls.
bool rsa(const PackOptions& o, Rng& rng, const std::vector<double>& r, double height,
         std::vector<double>& x, std::vector<double>& y) {
  const double rmax = *std::max_element(r.begin(), r.end());
  const double cell = 2.02 * rmax;
  const long nx = std::max(1L, static_cast<long>(o.width / cell));
  const long ny = std::max(1L, static_cast<long>(height / cell));
  const double cx = o.width / nx, cy = height / ny;
  std::vector<std::vector<int>> cells(nx * ny);
  x.assign(r.size(), 0);
  y.assign(r.size(), 0);
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double ri = r[k], c = 0.01 * ri;
    if (o.width < 2 * (ri + c) || height < 2 * (ri + c)) return false;
    bool placed = false;
    for (int attempt = 0; attempt < 20000 && !placed; ++attempt) {
      const double px = rng.uniform(ri + c, o.width - ri - c);
      const double py = rng.uniform(ri + c, height - ri - c);
      const long ix = std::min(nx - 1, static_cast<long>(px / cx));
      const long iy = std::min(ny - 1, static_cast<long>(py / cy));
      bool ok = true;
      for (long ay = std::max(0L, iy - 1); ok && ay <= std::min(ny - 1, iy + 1); ++ay)
        for (long ax = std::max(0L, ix - 1); ok && ax <= std::min(nx - 1, ix + 1); ++ax)
          for (int j : cells[ay * nx + ax]) {
            const double s = ri + r[j] + 0.01 * (ri + r[j]);
            if ((x[j] - px) * (x[j] - px) + (y[j] - py) * (y[j] - py) < s * s) {
              ok = false;
              break;
            }
          }
      if (ok) {
        x[k] = px;
        y[k] = py;
        cells[iy * nx + ix].push_back(static_cast<int>(k));
        placed = true;
      }
    }
    if (!placed) return false;
  }
  return true;
}

}  // namespace

double project_overlaps(std::vector<double>& x, std::vector<double>& y,
                        const std::vector<double>& r, double width, double tol,
                        double* worst_before) {
  const std::size_t n = r.size();
  std::vector<double> x0 = x, y0 = y;
  const double rmax = *std::max_element(r.begin(), r.end());
  CellGrid grid;
  if (worst_before) *worst_before = 0;
  for (int sweep = 0; sweep < 100000; ++sweep) {
    double worst = 0;
    bool moved = false;
    // Walls first, then pairs in a fixed order (Gauss-Seidel on the overlaps): a pair
    // overlapping by more than tol/2 of its radii sum is pushed apart along its normal
    // by its overlap plus a hair, half each. Done when a whole sweep moves nothing.
    for (std::size_t i = 0; i < n; ++i) {
      worst = std::max({worst, (r[i] - x[i]) / r[i], (x[i] + r[i] - width) / r[i], (r[i] - y[i]) / r[i]});
      const double cx = std::min(std::max(x[i], r[i]), width - r[i]), cy = std::max(y[i], r[i]);
      moved = moved || cx != x[i] || cy != y[i];
      x[i] = cx;
      y[i] = cy;
    }
    grid.build(x, y, 2.0 * rmax * (1 + 1e-9));
    for (std::size_t i = 0; i < n; ++i) {
      grid.for_neighbours(i, [&](std::size_t j) {
        const double dx = x[j] - x[i], dy = y[j] - y[i];
        const double d = std::hypot(dx, dy), s = r[i] + r[j];
        const double over = s - d;
        worst = std::max(worst, over / s);
        if (over <= 0.5 * tol * s || d == 0) return;
        const double push = 0.5 * over + 1e-14 * s;
        const double ux = dx / d, uy = dy / d;
        x[i] -= push * ux; y[i] -= push * uy;
        x[j] += push * ux; y[j] += push * uy;
        moved = true;
      });
    }
    if (sweep == 0 && worst_before) *worst_before = std::max(0.0, worst);
    if (!moved) break;
  }
  double shift = 0;
  for (std::size_t i = 0; i < n; ++i) shift = std::max(shift, std::hypot(x[i] - x0[i], y[i] - y0[i]));
  return shift;
}

double worst_overlap(const std::vector<double>& x, const std::vector<double>& y,
                     const std::vector<double>& r, double width) {
  double worst = 0;
  for (std::size_t i = 0; i < r.size(); ++i)
    worst = std::max({worst, -(x[i] - r[i]) / r[i], (x[i] + r[i] - width) / r[i], -(y[i] - r[i]) / r[i]});
  CellGrid g;
  g.build(x, y, 2.0 * *std::max_element(r.begin(), r.end()));
  for (std::size_t i = 0; i < r.size(); ++i)
    g.for_neighbours(i, [&](std::size_t j) {
      const double s = r[i] + r[j];
      worst = std::max(worst, (s - std::hypot(x[j] - x[i], y[j] - y[i])) / s);
    });
  return worst;
}

void remove_overlaps(std::vector<double>& x, std::vector<double>& y, std::vector<double>& r,
                     double width, PackResult& res) {
  res.max_shift = project_overlaps(x, y, r, width, 1e-12, &res.overlap_before);
  const double w = worst_overlap(x, y, r, width);
  if (w > 1e-12) {
    res.radius_scale = 1.0 - 2.0 * w;
    for (auto& v : r) v *= res.radius_scale;
    for (std::size_t i = 0; i < r.size(); ++i) {  // stay on the floor and inside the walls
      y[i] = std::max(y[i], r[i]);
      x[i] = std::min(std::max(x[i], r[i]), width - r[i]);
    }
  }
}

PackResult make_packing(const PackOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.n < 1) throw std::invalid_argument("--n must be >= 1");
  if (!(o.radius > 0) || !(o.width > 2 * o.radius)) throw std::invalid_argument("bad --radius/--width");
  if (!o.radii.empty() && static_cast<long>(o.radii.size()) != o.n)
    throw std::invalid_argument("--n and --radii disagree");
  PackResult res;
  Rng rng(o.seed);
  std::vector<double> r(o.n, o.radius);
  if (!o.radii.empty())
    r = o.radii;
  else if (o.radius_max > o.radius)
    for (auto& v : r) v = rng.uniform(o.radius, o.radius_max);
  double area = 0;
  for (double v : r) area += M_PI * v * v;
  double height = area / (o.fraction * o.width);
  std::vector<double> x, y;
  while (!rsa(o, rng, r, height, x, y)) height *= 1.1;  // too dense for RSA: a taller box
  res.loose_height = height;

  // The box with the grains at (x, y), at rest, without breakage; bodies not finished.
  auto box = [&]() {
    World w;
    w.width = o.width;
    w.thickness = o.thickness;
    w.gx = 0;
    w.gy = -o.gravity;
    w.mu = w.wall_mu = o.friction;
    for (long k = 0; k < o.n; ++k) w.add_grain(k, -1, 0, x[k], y[k], r[k], o.density, 0, 0, 0);
    return w;
  };
  // Settle: without piston.
  World w = box();
  w.finish_bodies();
  Parameters p;
  p.step.dt = o.dt;
  p.step.tolerance = o.tolerance;
  p.step.max_iterations = o.max_iterations;
  p.step.local_iterations = 1;
  // Settle until every grain is slower than rest_speed for rest_steps steps.
  auto settle = [&](World world, long& steps, double& time, long& not_conv, bool& at_rest,
                    const char* stage) {
    Simulation sim(std::move(world), p);
    long still = 0;
    const long max_steps = static_cast<long>(std::ceil(o.max_time / o.dt));
    StepRecord rec;
    while (sim.steps() < max_steps) {
      if (!sim.advance(rec)) throw std::runtime_error(std::string("the ") + stage + " run became unstable");
      if (!rec.info.solve.converged) ++not_conv;
      double vmax = 0;
      for (std::size_t i = 0; i < sim.world().n(); ++i)
        vmax = std::max(vmax, std::hypot(sim.world().body[i].vx, sim.world().body[i].vy));
      still = vmax < o.rest_speed ? still + 1 : 0;
      if (!o.quiet && sim.steps() % 1000 == 0)
        std::cerr << "pack (" << stage << "): t = " << sim.time() << " s, max speed " << vmax << " m/s\n";
      if (still >= o.rest_steps) {
        at_rest = true;
        break;
      }
    }
    steps = sim.steps();
    time = sim.time();
    x = sim.world().x;
    y = sim.world().y;
  };
  settle(std::move(w), res.steps, res.settle_time, res.not_converged, res.at_rest, "settling");
  if (o.seat_pressure > 0) {
    // Seat it as a test rig does before loading: a pressure piston on the top grain at
    // seat_pressure until at rest, then lifted off (rigid grains keep no elastic energy).
    World s = box();
    double top = 0;
    for (long k = 0; k < o.n; ++k) top = std::max(top, y[k] + r[k]);
    s.has_piston = true;
    s.pressure_piston = true;
    s.piston_y = top;
    s.piston_mass = 0.01;
    s.pressure0 = o.seat_pressure;
    s.finish_bodies();
    res.seated = true;
    settle(std::move(s), res.seat_steps, res.seat_time, res.not_converged, res.seat_at_rest, "seating");
    res.at_rest = res.at_rest && res.seat_at_rest;
  }
  remove_overlaps(x, y, r, o.width, res);
  // Sort bottom to top in bands of one diameter, left to right in a band: ids then run
  // through the packing in space, which keeps the solver's memory accesses local.
  const double band = 2.0 * *std::max_element(r.begin(), r.end());
  std::vector<std::size_t> order(o.n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    long ba = static_cast<long>(y[a] / band), bb = static_cast<long>(y[b] / band);
    if (ba != bb) return ba < bb;
    return x[a] != x[b] ? x[a] < x[b] : a < b;
  });
  for (std::size_t k : order) {
    res.x.push_back(x[k]);
    res.y.push_back(y[k]);
    res.r.push_back(r[k]);
    res.height = std::max(res.height, y[k] + r[k]);
  }
  res.overlap_after = worst_overlap(res.x, res.y, res.r, o.width);
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace dem2d
