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

namespace {
// Largest overlap (relative to the radii sum) or wall crossing (relative to the radius).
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
}  // namespace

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

namespace {

void write_packing(const PackOptions& o, const PackResult& res, const std::string& cmdline) {
  std::FILE* f = std::fopen(o.out.c_str(), "w");
  if (!f) throw std::runtime_error(o.out + ": cannot write");
  std::fprintf(f, "# Grains packing generated by %s\n", version_line().c_str());
  std::fprintf(f, "# command: %s\n", cmdline.c_str());
  std::fprintf(f, "# %ld discs, radius %s..%s m, box width %s m, seed %llu; density %s kg/m^3, friction %s, thickness %s m, gravity %s m/s^2\n",
               o.n, py_repr(o.radius).c_str(), py_repr(std::max(o.radius, o.radius_max)).c_str(),
               py_repr(o.width).c_str(), static_cast<unsigned long long>(o.seed),
               py_repr(o.density).c_str(), py_repr(o.friction).c_str(),
               py_repr(o.thickness).c_str(), py_repr(o.gravity).c_str());
  std::fprintf(f, "# 1. random sequential addition at area fraction %s in a box %s m high (1 %% clearance)\n",
               py_repr(o.fraction).c_str(), fmt_g(res.loose_height, 6).c_str());
  std::fprintf(f, "# 2. settled under gravity by dem2d (rigid discs, Moreau-Jean theta = 0.5, bipotential Gauss-Seidel, dt %s s, tolerance %s): %s after %s s (%ld steps, %ld not converged)\n",
               py_repr(o.dt).c_str(), py_repr(o.tolerance).c_str(),
               res.at_rest ? "at rest" : "NOT at rest", fmt_g(res.settle_time, 6).c_str(), res.steps,
               res.not_converged);
  std::fprintf(f, "# 3. overlaps removed by projection (pairs pushed apart along their normals until none exceeds 1e-12 of the radii sum): worst overlap %s of the radii sum before, %s after; largest move %s m\n",
               fmt_g(res.overlap_before, 3).c_str(), fmt_g(res.overlap_after, 3).c_str(),
               fmt_g(res.max_shift, 3).c_str());
  if (res.seated)
    std::fprintf(f, "# 2b. seated under a pressure piston of %s Pa (mass 0.01 kg) on the top grain: %s after %s s (%ld steps), then the piston lifted off\n",
                 py_repr(o.seat_pressure).c_str(), res.seat_at_rest ? "at rest" : "NOT at rest",
                 fmt_g(res.seat_time, 6).c_str(), res.seat_steps);
  if (res.radius_scale != 1)
    std::fprintf(f, "# 4. the projection left overlaps: all radii scaled by %s\n",
                 py_repr(res.radius_scale).c_str());
  std::fprintf(f, "# top of the packing y = %s m; ids bottom to top in bands of one diameter\n",
               py_repr(res.height).c_str());
  std::fprintf(f, "x,y,radius\n");
  for (std::size_t k = 0; k < res.r.size(); ++k)
    std::fprintf(f, "%s,%s,%s\n", py_repr(res.x[k]).c_str(), py_repr(res.y[k]).c_str(),
                 py_repr(res.r[k]).c_str());
  std::fclose(f);
}

void write_scene(const PackOptions& o, const PackResult& res);
}  // namespace

int tile_command(const std::vector<std::string>& a) {
  PackOptions o;
  std::string in;
  long copies = 1;
  try {
    for (size_t k = 0; k < a.size(); ++k) {
      auto val = [&]() -> std::string {
        if (k + 1 >= a.size()) throw std::invalid_argument(a[k] + " needs a value");
        return a[++k];
      };
      if (a[k] == "--copies") copies = std::stol(val());
      else if (a[k] == "--width") o.width = std::stod(val());
      else if (a[k] == "--out") o.out = val();
      else if (a[k] == "--scene-out") o.scene_out = val();
      else if (a[k] == "--density") o.density = std::stod(val());
      else if (a[k] == "--friction") o.friction = std::stod(val());
      else if (a[k] == "--thickness") o.thickness = std::stod(val());
      else if (!a[k].empty() && a[k][0] == '-') throw std::invalid_argument("unknown option " + a[k]);
      else in = a[k];
    }
    if (in.empty() || o.out.empty() || copies < 1) throw std::invalid_argument("usage: dem2d tile IN.csv --copies K --width W --out OUT.csv");
    GrainsCsv g = read_grains_csv(in);
    PackResult res;
    std::vector<double> x, y, r;
    for (long c = 0; c < copies; ++c)
      for (size_t k = 0; k < g.x.size(); ++k) {
        x.push_back(g.x[k] + c * o.width);
        y.push_back(g.y[k]);
        r.push_back(g.radius[k]);
      }
    const double width = copies * o.width;
    remove_overlaps(x, y, r, width, res);
    res.overlap_after = worst_overlap(x, y, r, width);
    for (size_t k = 0; k < r.size(); ++k) res.height = std::max(res.height, y[k] + r[k]);
    std::FILE* f = std::fopen(o.out.c_str(), "w");
    if (!f) throw std::runtime_error(o.out + ": cannot write");
    std::fprintf(f, "# %ld copies side by side of %s (box width %s m each, %s m in all), by %s\n",
                 copies, in.c_str(), py_repr(o.width).c_str(), py_repr(width).c_str(),
                 version_line().c_str());
    std::fprintf(f, "# overlaps: worst %s of the radii sum before projection, %s after, largest move %s m; radii scaled by %s\n",
                 fmt_g(res.overlap_before, 3).c_str(), fmt_g(res.overlap_after, 3).c_str(),
                 fmt_g(res.max_shift, 3).c_str(), py_repr(res.radius_scale).c_str());
    for (auto& c : g.comments) std::fprintf(f, "# (source)%s\n", c.c_str());
    std::fprintf(f, "x,y,radius\n");
    for (size_t k = 0; k < r.size(); ++k)
      std::fprintf(f, "%s,%s,%s\n", py_repr(x[k]).c_str(), py_repr(y[k]).c_str(), py_repr(r[k]).c_str());
    std::fclose(f);
    o.n = static_cast<long>(r.size());
    o.width = width;
    if (!o.scene_out.empty()) write_scene(o, res);
    std::cout << o.out << ": " << r.size() << " discs in a box " << py_repr(width) << " m wide, top "
              << py_repr(res.height) << " m, overlap " << fmt_g(res.overlap_before, 3) << " -> "
              << fmt_g(res.overlap_after, 3) << ", radii scaled by " << py_repr(res.radius_scale) << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "dem2d tile: " << e.what() << "\n";
    return 2;
  }
}

namespace {
void write_scene(const PackOptions& o, const PackResult& res) {
  std::FILE* f = std::fopen(o.scene_out.c_str(), "w");
  if (!f) throw std::runtime_error(o.scene_out + ": cannot write");
  std::string file = o.out.substr(o.out.find_last_of('/') + 1);
  std::fprintf(f,
               "# Generated by dem2d pack: the packing %s at rest under a pressure piston touching its top.\n"
               "name = \"pack%ld\"\nthickness = %s\ngravity = [0.0, %s]\nduration = 0.001\n"
               "output_interval = 0.0001\n\n[material]\ndensity = %s\nfriction = %s\n\n"
               "[box]\nwidth = %s\n\n[piston]\ny0 = %s\ncontrol = \"pressure\"\nmass = 0.01\n"
               "pressure0 = 1.0e5\n\n[grains]\nfile = \"%s\"\n",
               file.c_str(), o.n, py_repr(o.thickness).c_str(), py_repr(-o.gravity).c_str(),
               py_repr(o.density).c_str(), py_repr(o.friction).c_str(), py_repr(o.width).c_str(),
               py_repr(res.height).c_str(), file.c_str());
  std::fclose(f);
}

}  // namespace

namespace {
// One radius per line; '#' lines, blank lines and a non-numeric header are skipped.
std::vector<double> read_radii(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read the radii");
  std::vector<double> r;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(line, &used);
    } catch (const std::exception&) {
      if (first) { first = false; continue; }
      throw std::invalid_argument(path + ": not a radius: " + line);
    }
    first = false;
    if (!(v > 0)) throw std::invalid_argument(path + ": radius must be > 0: " + line);
    r.push_back(v);
  }
  if (r.empty()) throw std::invalid_argument(path + ": no radii");
  return r;
}
}  // namespace

int pack_command(const std::vector<std::string>& a) {
  PackOptions o;
  std::string cmdline = "dem2d pack";
  try {
    for (size_t k = 0; k < a.size(); ++k) {
      auto val = [&]() -> std::string {
        if (k + 1 >= a.size()) throw std::invalid_argument(a[k] + " needs a value");
        return a[++k];
      };
      const std::string& x = a[k];
      if (x == "--n") o.n = std::stol(val());
      else if (x == "--radius") o.radius = std::stod(val());
      else if (x == "--radius-max") o.radius_max = std::stod(val());
      else if (x == "--width") o.width = std::stod(val());
      else if (x == "--density") o.density = std::stod(val());
      else if (x == "--friction") o.friction = std::stod(val());
      else if (x == "--thickness") o.thickness = std::stod(val());
      else if (x == "--gravity") o.gravity = std::stod(val());
      else if (x == "--seed") o.seed = std::stoull(val());
      else if (x == "--fraction") o.fraction = std::stod(val());
      else if (x == "--dt") o.dt = std::stod(val());
      else if (x == "--tolerance") o.tolerance = std::stod(val());
      else if (x == "--max-iterations") o.max_iterations = std::stoi(val());
      else if (x == "--rest-speed") o.rest_speed = std::stod(val());
      else if (x == "--seat-pressure") o.seat_pressure = std::stod(val());
      else if (x == "--rest-steps") o.rest_steps = std::stol(val());
      else if (x == "--max-time") o.max_time = std::stod(val());
      else if (x == "--out") o.out = val();
      else if (x == "--scene-out") o.scene_out = val();
      else if (x == "--radii") o.radii = read_radii(val());
      else if (x == "--quiet") o.quiet = true;
      else throw std::invalid_argument("unknown option " + x);
      if (x != "--out" && x != "--scene-out" && x != "--quiet") cmdline += " " + x + " " + a[k];
    }
    if (o.out.empty()) throw std::invalid_argument("--out FILE is required");
    if (!o.radii.empty()) {
      o.n = static_cast<long>(o.radii.size());
      o.radius = *std::min_element(o.radii.begin(), o.radii.end());
      o.radius_max = *std::max_element(o.radii.begin(), o.radii.end());
    }
    PackResult res = make_packing(o);
    write_packing(o, res, cmdline + " --out " + o.out);
    if (!o.scene_out.empty()) write_scene(o, res);
    std::cout << o.out << ": " << o.n << " discs, top " << py_repr(res.height) << " m, "
              << (res.at_rest ? "at rest" : "NOT at rest") << " after " << res.settle_time
              << " s (" << res.steps << " steps, " << res.wall_seconds << " s wall), overlap "
              << fmt_g(res.overlap_before, 3) << " -> " << fmt_g(res.overlap_after, 3)
              << ", largest move " << fmt_g(res.max_shift, 3) << " m\n";
    return res.at_rest ? 0 : 3;
  } catch (const std::exception& e) {
    std::cerr << "dem2d pack: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace dem2d
