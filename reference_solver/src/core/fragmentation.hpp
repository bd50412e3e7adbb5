// Fragmentation: a grain failing Coulomb-Mohr is replaced by the fragments of a pattern
// (scenes/schema.toml [pattern.apollonian12]: 2 x a/2, 2 x a/3, 4 x a/6, 4 x a/11, all
// tangent to the parent), rotated so that the two a/2 fragments lie along e1, the least
// compressive principal direction (s1): the split between them runs along the load, as
// in diametral splitting. Fragments inherit the rigid velocity field v + omega z^d of
// the parent and its generation + 1; ids follow the pattern's order.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "schema.hpp"
#include "world.hpp"

namespace dem2d {

struct FragmentationParams {
  bool enabled = false;
  double sigma_t = 0, sigma_c = 0;
  int max_generation = 0;   // 0: no cap
  double min_radius = 0;    // comminution limit: smaller grains do not break
  bool conserve_mass = false;  // "conserve": density scaled so the parent's mass is kept
  std::vector<Fragment> pattern;
};

struct Breakage {
  std::int64_t id;
  double x, y, radius;
  int generation;
  double s1, s2, angle;  // angle of the s2 (most compressive) direction, in (-pi/2, pi/2]
  std::vector<std::int64_t> fragments;
};

// Checks every grain (increasing id) against Coulomb-Mohr with w.sxx/syy/sxy and breaks
// the failing ones; returns the breakages in order.
std::vector<Breakage> fragment(World& w, const FragmentationParams& p);

// Breaks grain index i along principal direction phi1 (no criterion): used by fragment()
// and by tests.
Breakage break_grain(World& w, std::size_t i, double phi1, const FragmentationParams& p,
                     std::vector<char>& keep);

}  // namespace dem2d
