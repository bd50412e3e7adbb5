// A certificate that a step's contact problem has no solution (a rigid jam). By Farkas'
// lemma: if y >= 0, one per contact, balances on every free DOF, H_n,free^T y = 0, and
//     q.y = sum_a y_a qbar_a < 0,
// where qbar_a is the normal velocity that the imposed motions (kinematic walls) and the
// gap shift give contact a, then every solution would need y.u_n = q.y < 0, while the
// law forces u_n >= 0 (u^ in K* = {a >= mu |b|} reads u_n + mu |u_t| >= mu |u_t|): no
// frictional solution exists, for any friction, since y.u_n = qbar.y does not depend on
// the impulses nor on the grains' velocities. (q.y with q at the free velocities is the
// same number: the grains' part cancels by the balance.) The normals pass through the
// disc centres, so rotations drop out; the free DOFs are the grains' x, y and a
// pressure-driven piston's y (every DOF with a positive inverse mass). y comes from the
// LP  min qbar.y  s.t.  H_n,free^T y = 0, y >= 0, sum y = 1  (GLPK's simplex), and is then
// checked afresh in double precision: the equilibrium error ||H^T y||_inf / ||y||_inf
// (the normals are unit vectors) must be below 1e-10 and q.y below -1e-8 max|qbar|.
// For a dumped problem (W only, fc2d.hpp): {r_n >= 0, W_nn r_n + q_n >= 0} is infeasible
// iff (Gale) some y >= 0 has W_nn y <= 0 and q_n.y < 0; W = H M^-1 H^T is positive
// semidefinite, so then W (y, 0) = 0 and the frictional problem is infeasible too. The
// check there is ||W_{., n} y||_inf / (max|W| ||y||_inf) < 1e-10.
// Not finding a certificate proves nothing: only the frictionless normal problem is tested.
#pragma once
#include <string>
#include <vector>

#include "contact_table.hpp"
#include "fc2d.hpp"
#include "world.hpp"

namespace dem2d {

struct Certificate {
  bool infeasible = false;        // a verified ray: no solution exists
  bool lp_optimal = false;        // GLPK returned a candidate y
  double power = 0;               // q.y, m/s with sum y = 1 (< 0 for a certificate)
  double equilibrium_error = 0;   // relative, see above
  std::vector<double> y;          // one per contact (table or file order), sum 1
  std::string summary;
};

// free_velocities: the bodies at the step's free velocities (BodyMetric::free), inverse
// masses included (they say which DOFs are free); the contacts carry normals and shifts.
Certificate normal_infeasibility(const std::vector<Contact>& c, const Body* free_velocities,
                                 std::size_t nbodies);
Certificate normal_infeasibility(const Fc2dProblem& p);

}  // namespace dem2d
