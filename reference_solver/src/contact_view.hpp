// The step's contacts as the Gauss-Seidel kernel reads them: structure of arrays in solve
// order. Contacts are coloured so that no two contacts of a colour share a dynamic body
// (Box2D v3's constraint_graph.c is the model): a colour's contacts are independent, so
// they are solved 4 at a time (AVX2 lanes of doubles) or split between threads, and the
// result does not depend on how. Each colour is padded to a multiple of 4 lanes with
// inert contacts on a dummy body; contacts that find no colour (and every contact of a
// dynamic piston, which touches many) form the overflow, solved one by one at the end of
// each sweep. Body velocities sit in 32-byte records (one AVX2 register each).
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

struct ContactView {
  // Per slot: colour blocks (each a multiple of kLanes slots), then the overflow.
  std::vector<std::int32_t> bi, bj, table;  // body indices (into v); table index or -1
  std::vector<double> nx, ny, ri, rj, gamma, shift, shift_t, gshift, mu, wn, wt;
  std::vector<double> imi, iIi, imj, iIj;  // inverse mass / inertia of i and j (lanes)
  std::vector<double> rn, rt, qn, qt;      // impulses; free local velocities (shift incl.)
  std::vector<std::size_t> colour_begin;   // slot ranges: [begin[c], begin[c + 1])
  std::size_t overflow_begin = 0, slots = 0;
  // Bodies: the table's body indices, then the dummy (padding lanes, fixed walls).
  std::vector<BodyVel> v;
  std::vector<double> bimx, bimy, biI;  // per body inverse masses (the overflow's kernel)
  std::size_t bodies = 0;
  int local_iterations = 1;

  std::size_t colours() const { return colour_begin.size() - 1; }
  // Builds the view of the table's contacts (with their impulses) and of the bodies.
  // A body is dynamic when it has an inverse mass; a contact runs in the lanes when
  // both its bodies are isotropic (imx = imy: discs and fixed walls), otherwise (the
  // dynamic piston moves along y only) in the overflow.
  void build(const std::vector<Contact>& c, const Body* b, std::size_t nbodies,
             const double* qn, const double* qt, const double* wn, const double* wt,
             int local_iterations);
  // Writes impulses back to the table and velocities back to the bodies.
  void write_back(std::vector<Contact>& c, Body* b) const;
};

}  // namespace dem2d
