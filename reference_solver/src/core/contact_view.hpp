// The step's contacts as the Gauss-Seidel kernel reads them, in solve order. Contacts are
// coloured so that no two contacts of a colour share a dynamic body (Box2D v3's
// constraint_graph.c is the model): a colour's contacts are independent, so they are
// solved 4 at a time (AVX2 lanes of doubles; two blocks, 8, with AVX-512) or split between
// threads, and the result does not depend on how. Each colour is padded to a multiple of 4
// lanes with inert contacts on a dummy body; contacts that find no colour (and every
// contact of a dynamic piston, which touches many) form the overflow, solved one by one at
// the end of each sweep. Storage is blocks of 4 contacts, each field 4 wide (Box2D's
// b2ContactConstraintSIMD): one pointer reaches a group's every field. Body velocities sit
// in 32-byte records (one AVX2 register each).
// A fixed wall (no inverse mass) keeps its velocity through the solve: it is folded into
// the contact's shifts (u_n gains V.n, u_t gains V.t - r_j W) and the contact's j becomes
// the dummy body, whose velocity stays zero and which is never written: contacts of one
// colour share no body they write.
#pragma once
#include <cstdint>
#include <vector>

#include "contact_table.hpp"
#include "world.hpp"

namespace dem2d {

constexpr int kLanes = 4;
constexpr int kMaxColours = 24;

struct BodyVel {
  double vx, vy, w, pad;
};

// The fields of a contact slot (X-macro: declared, accessed and built from one list).
// The kernel's (hot) fields stream through every sweep; the others live apart.
#define DEM2D_LANE_FIELDS(X)                                                              \
  X(nx) X(ny) X(ri) X(rj) X(gamma) X(shift) X(shift_t) X(mu) X(wn) X(wt)                  \
  X(imi) X(iIi) X(imj) X(iIj) X(inv) X(rn) X(rt) X(sfix)
#define DEM2D_COLD_FIELDS(X) X(gshift) X(qn) X(qt)
// nx, ny: normal; ri, rj: lever arms; gamma: bipotential step; shift, shift_t: what u_n,
// u_t gain besides the bodies (gap shift, folded wall velocity); gshift: the gap shift
// alone; mu: friction; wn, wt: local Delassus diagonal; imi, imj: inverse masses;
// iIi, iIj: inverse inertia x lever arm; inv: 1 / (1 + mu^2), the slip projection's
// denominator; rn, rt: impulses; sfix: the frozen normal shift mu |u_t| (the fixed point
// on s, bipotential.hpp); qn, qt: free local velocities.

#define DEM2D_DECLARE(f) double f[kLanes];
struct alignas(32) LaneBlock {
  DEM2D_LANE_FIELDS(DEM2D_DECLARE)
  std::int32_t oi[kLanes], oj[kLanes];  // byte offsets of the bodies i, j in v
  // Which lanes write their bodies: bit l for i of lane l, bit 4 + l for j. Within a
  // colour, contacts with a dynamic j come first: all but at most two groups per colour
  // write all 4 or none of their j.
  std::uint32_t writes;
};
struct alignas(32) ColdBlock {
  DEM2D_COLD_FIELDS(DEM2D_DECLARE)
  std::int32_t bi[kLanes], bj[kLanes];  // body indices (into v)
  std::int32_t table[kLanes];           // the slot's table index, -1 for padding
};
#undef DEM2D_DECLARE

struct ContactView {
  std::vector<LaneBlock> blk;
  std::vector<ColdBlock> cold;
  std::vector<std::size_t> colour_begin;  // slot ranges: [begin[c], begin[c + 1])
  std::size_t overflow_begin = 0, slots = 0;
  // Bodies: the table's body indices, then the dummy (padding lanes, fixed walls).
  std::vector<BodyVel> v;
  std::vector<double> bimx, bimy, biI;  // per body inverse masses (the overflow's kernel)
  std::size_t bodies = 0;
  int local_iterations = 1;

#define DEM2D_ACCESS(f)                                                                  \
  double& f(std::size_t s) { return blk[s / kLanes].f[s % kLanes]; }                     \
  double f(std::size_t s) const { return blk[s / kLanes].f[s % kLanes]; }
  DEM2D_LANE_FIELDS(DEM2D_ACCESS)
#undef DEM2D_ACCESS
  std::int32_t bi(std::size_t s) const { return cold[s / kLanes].bi[s % kLanes]; }
  std::int32_t bj(std::size_t s) const { return cold[s / kLanes].bj[s % kLanes]; }
  std::int32_t table(std::size_t s) const { return cold[s / kLanes].table[s % kLanes]; }

  std::size_t colours() const { return colour_begin.size() - 1; }
  // Builds the view of the table's contacts (with their impulses) and of the bodies. A
  // body is dynamic when it has an inverse mass; a contact runs in the lanes when both
  // its bodies are isotropic (imx = imy: discs and fixed walls), otherwise (the dynamic
  // piston moves along y only) in the overflow.
  void build(const std::vector<Contact>& c, const Body* b, std::size_t nbodies,
             const double* qn, const double* qt, const double* wn, const double* wt,
             int local_iterations);
  // Writes impulses back to the table and velocities back to the bodies.
  void write_back(std::vector<Contact>& c, Body* b) const;
};

}  // namespace dem2d
