// The contact table (the paper's connectivity table): every pair whose gap is below the
// alert distance, in a fixed order (by grain id, then partner id, walls last), carrying
// the impulses from one step to the next so that Gauss-Seidel starts warm.
#pragma once
#include <cstdint>
#include <vector>

#include "grid.hpp"
#include "world.hpp"

namespace dem2d {

// Hot data of one contact, read and written by every Gauss-Seidel sweep.
struct Contact {
  std::int32_t i, j;  // body indices: grain i, grain j > i or wall body n + k
  double nx, ny;      // unit normal from i to j; tangent t = (-ny, nx)
  double ri, rj;      // lever arms: centre of i / j to the contact point (0 for walls)
  double gamma;       // bipotential step, gamma_rel / W_nn
  double shift;       // max(g~, 0) / h: the rate at which the predicted gap may close
  double rn, rt;      // impulses on j (on i: the opposite), N s
  double mu;          // Coulomb friction of the pair (grain-grain or grain-wall)
};

// Applies the impulse increment (dn, dt), in the contact's [n, t], to j and its opposite
// to i: v += M^-1 H^T dr, the torque through each lever arm.
inline void push_impulse(const Contact& c, Body* b, double dn, double dt) {
  Body& bi = b[c.i];
  Body& bj = b[c.j];
  const double px = dn * c.nx - dt * c.ny, py = dn * c.ny + dt * c.nx;
  bj.vx += bj.imx * px;
  bj.vy += bj.imy * py;
  bj.w -= bj.iI * c.rj * dt;
  bi.vx -= bi.imx * px;
  bi.vy -= bi.imy * py;
  bi.w -= bi.iI * c.ri * dt;
}

struct ContactTable {
  std::vector<Contact> c;
  std::vector<std::uint64_t> key;  // (id_i << 32) | partner (grain id, or 0xfffffff0 + wall)
  std::vector<double> gap;         // gap at the beginning of the step, m (< 0: overlap)
  std::vector<double> px, py;      // contact point, m
  std::vector<double> qn, qt;      // free local velocity (impulses zero), shift included
  std::vector<double> wn, wt;      // diagonal of the local Delassus block (W_nt = 0 for discs)
  std::int64_t id_limit = 0;       // next free grain id when built: larger ids are newborn

  std::size_t size() const { return c.size(); }
  void clear();
};

struct DetectStats {
  long pairs_tested = 0;  // grain pairs whose distance was computed
  long new_overlaps = 0;  // contacts that appear already overlapping (missed or tunnelled)
  double worst_new_overlap = 0;
};

// Rebuilds `table` for the current positions, keeping impulses of persisting pairs from
// `old` (same key). `alert` is the activation distance as a fraction of the smaller
// radius, `reach` an absolute distance added to it (what a step can close).
DetectStats detect_contacts(const World& w, double alert, double reach, CellGrid& grid,
                            const ContactTable& old, ContactTable& table);

}  // namespace dem2d
