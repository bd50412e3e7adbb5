// The mechanical state: rigid discs (3 DOF each), three fixed walls and an optional piston.
#pragma once
#include <cstdint>
#include <vector>

namespace dem2d {

// What the contact solver touches for one body: velocities and inverse masses, 48 bytes
// so that one body is one cache line. Walls are bodies too (inverse masses 0, or the
// pressure piston's 1/M on its one vertical DOF), so one kernel serves every contact.
struct Body {
  double vx, vy, w;     // velocity, angular velocity
  double imx, imy, iI;  // inverse masses along x, y and inverse inertia
};

enum Wall : int { kFloor = 0, kLeft = 1, kRight = 2, kPiston = 3, kWalls = 4 };
inline std::int64_t wall_id(int k) { return -1 - k; }  // floor -1, left -2, right -3, piston -4

struct World {
  // Grains, in increasing id (initial grains 0..n-1, fragments appended with new ids).
  std::vector<std::int64_t> id, parent;
  std::vector<int> generation;
  std::vector<double> x, y, r, rho, m, I;
  std::vector<double> sxx, syy, sxy;  // grain stress of the last solve (eq. 4), Pa
  std::vector<Body> body;             // n grains, then the kWalls wall bodies

  double width = 0, thickness = 0, gx = 0, gy = 0;
  double mu = 0, wall_mu = 0;  // Coulomb friction grain-grain, grain-wall
  bool has_piston = false, pressure_piston = false, press = false;
  double piston_y = 0, piston_speed = 0;  // velocity / press: downward speed (of the crosshead)
  double piston_mass = 0, pressure0 = 0, pressure_rate = 0;
  double press_stiffness = 0, crosshead_y0 = 0;  // press: spring force k (y_c(t) - piston_y)
  std::int64_t next_id = 0;
  long broken = 0;

  std::size_t n() const { return id.size(); }
  // The piston has a velocity of its own (pressure, press), not an imposed one.
  bool dynamic_piston() const { return has_piston && (pressure_piston || press); }
  double crosshead_y(double t) const { return crosshead_y0 - piston_speed * t; }
  Body& wall(int k) { return body[n() + k]; }
  const Body& wall(int k) const { return body[n() + k]; }

  // Appends a grain at rest-free state; call finish_bodies() after a batch.
  void add_grain(std::int64_t gid, std::int64_t par, int gen, double x_, double y_, double r_,
                 double rho_, double vx, double vy, double w);
  // Rebuilds the wall bodies after grains were added or removed.
  void finish_bodies();
  // Keeps the grains whose flag is true (stable), then rebuilds the wall bodies.
  void keep(const std::vector<char>& flag);
  double mass() const;
  double kinetic_energy() const;
};

}  // namespace dem2d
