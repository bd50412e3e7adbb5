// The Delassus operator W = H M^-1 H^T of the contact table as a sparse matrix, 2 rows
// per contact in [n, t] (u = W r + q): contacts that share a body couple through that
// body's inverse masses; a body with no inverse mass (a fixed or kinematic wall) couples
// nothing; the pressure-driven piston, one vertical DOF, couples all of its contacts.
#pragma once
#include <Eigen/SparseCore>
#include <vector>

#include "contact_table.hpp"
#include "world.hpp"

namespace dem2d {

using SparseRows = Eigen::SparseMatrix<double, Eigen::RowMajor>;

// The 2x3 block of H for one contact on one of its bodies: u = G (vx, vy, w).
struct ContactJacobian {
  int body;
  double g[2][3];
};

// u = (v_j - v_i).n, (v_j - v_i).t - rj w_j - ri w_i, t = (-n_y, n_x).
inline void contact_jacobians(const Contact& c, ContactJacobian& ji, ContactJacobian& jj) {
  const double tx = -c.ny, ty = c.nx;
  ji = {c.i, {{-c.nx, -c.ny, 0.0}, {-tx, -ty, -c.ri}}};
  jj = {c.j, {{c.nx, c.ny, 0.0}, {tx, ty, -c.rj}}};
}

SparseRows delassus(const std::vector<Contact>& c, const Body* b, std::size_t nbodies);

}  // namespace dem2d
