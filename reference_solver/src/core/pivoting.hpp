// The third stage of a step's contact solve: the 2D frictional contact problem
// u = W r + q of the steps Newton leaves unconverged, written as an LCP and solved by
// lexicographic Lemke (lemke.hpp). Per contact three LCP variables (Siconos's fc2d_tolcp):
//   z = (r_n, r_t + mu r_n, lambda),  w = (u_n, u_t + lambda, 2 mu r_n - z_2),
// so that r_t + mu r_n in [0, 2 mu r_n] is the cone |r_t| <= mu r_n and lambda > 0 is
// sliding with u_t = -lambda, r_t = mu r_n (the friction opposes u_t). Coulomb's law with
// Signorini's condition: the bipotential's solutions (de Saxce & Feng 1998), so the
// acceptance test is the stepper's contact_residual, as after Newton. Dense: a tableau of
// 3m x (6m + 2) doubles for m contacts (145 MB at m = 1000), O(m) pivots of O(m^2) each;
// hence for the rare steps the iterative stages leave, up to a size the scene sets.
#pragma once
#include <vector>

#include "contact_table.hpp"
#include "newton.hpp"
#include "newton_core.hpp"
#include "world.hpp"

namespace dem2d {

// Lemke on the LCP form of s; r (2 per contact) is its answer when solved.
struct FcLemke {
  bool solved = false, ray = false;
  int pivots = 0;
  std::vector<double> r;
};
FcLemke fc2d_lemke(const FcSystem& s);

struct PivotResult {
  bool solved = false;     // Lemke ended with z0 out of the basis
  bool converged = false;  // and contact_residual <= tolerance at its answer
  int pivots = 0;          // over the rounds
  int rounds = 0;          // LCPs solved (contacts an answer closes join the next one)
  int lcp_contacts = 0;    // contacts in the last LCP
  double residual = 0, seconds = 0;
};

// Same arguments as newton_solve (the problem's fields of o; its tolerance), called with
// the table at Newton's best iterate, which picks the contacts the LCP holds (at most
// max_contacts of them, else not solved). With converged, the table's rn, rt and the
// velocities are Lemke's answer; otherwise they are left as they came in.
PivotResult pivot_solve(std::vector<Contact>& c, Body* b, std::size_t nbodies,
                        const BodyMetric& metric, const NewtonOptions& o, int max_contacts);

}  // namespace dem2d
