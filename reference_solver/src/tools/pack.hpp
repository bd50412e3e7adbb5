// `dem2d pack`: a seeded random loose packing of discs in a box (random sequential
// addition, no overlap), settled under gravity by this solver until at rest, then
// projected so that no pair overlaps (rigid packings at rest keep overlaps of the order
// of the solver tolerance); written as a grains CSV with its provenance in '#' lines.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace dem2d {

struct PackOptions {
  long n = 32;
  double radius = 0.005, radius_max = 0;  // radius_max > radius: uniform polydispersity
  // --radii FILE: the radii themselves (one per line, '#' comments, an optional
  // header line), in the order they are placed; n is their count. Any grading.
  std::vector<double> radii;
  double width = 0.045, density = 1000, friction = 0.2, thickness = 0.01;
  double gravity = 9.81;
  std::uint64_t seed = 1;
  double fraction = 0.35;     // area fraction of the loose initial state
  double dt = 1e-4;           // settling time step
  double tolerance = 1e-5;    // settling Gauss-Seidel tolerance
  int max_iterations = 1000;
  double rest_speed = 1e-4;   // m/s: at rest when every grain is slower ...
  long rest_steps = 100;      // ... for this many consecutive steps
  double max_time = 20;       // s of simulated settling at most (per stage)
  double seat_pressure = 0;   // Pa: > 0 seats the settled packing under a pressure piston
  std::string out, scene_out;
  bool quiet = false;
};

struct PackResult {
  std::vector<double> x, y, r;
  double settle_time = 0, height = 0, loose_height = 0;
  long steps = 0, not_converged = 0;
  bool at_rest = false;
  bool seated = false, seat_at_rest = false;
  long seat_steps = 0;
  double seat_time = 0;
  double overlap_before = 0, overlap_after = 0, max_shift = 0, wall_seconds = 0;
  double radius_scale = 1;  // < 1 when the projection left overlaps and radii were shrunk
};

PackResult make_packing(const PackOptions& o);
// The commands (pack_command.cpp).
int pack_command(const std::vector<std::string>& args);
// `dem2d tile IN.csv --copies K --width W --out OUT.csv [--scene-out S.toml]`: K copies of
// a packing side by side in a box K times as wide (for scaling benchmarks), overlaps
// removed as by pack.
int tile_command(const std::vector<std::string>& args);

// Projection, then (when overlaps beyond 1e-12 of the radii sums remain, as after a
// coarse settling of a deep pile) all radii scaled down by twice the worst overlap.
void remove_overlaps(std::vector<double>& x, std::vector<double>& y, std::vector<double>& r,
                     double width, PackResult& res);

// Largest overlap (relative to the radii sum) or wall crossing (relative to the radius).
double worst_overlap(const std::vector<double>& x, const std::vector<double>& y,
                     const std::vector<double>& r, double width);

// Moves grains apart (and inside the walls) until no pair overlaps by more than
// tol*(r_i + r_j); returns the largest displacement. Deterministic (fixed order).
double project_overlaps(std::vector<double>& x, std::vector<double>& y,
                        const std::vector<double>& r, double width, double tol,
                        double* worst_before);

}  // namespace dem2d
