// Lemke's complementary pivoting for the linear complementarity problem
//   w = M z + q,  w >= 0,  z >= 0,  w.z = 0,
// with the lexicographic minimum-ratio rule that keeps it from cycling on degenerate
// (tied) pivots (Lemke 1965; Cottle, Pang & Stone 1992, sec. 4.4; the tableau and the tie
// tolerance of Siconos's lcp_lexicolemke). Dense tableau [q | I | -d | -M], d = 1, one
// row per equation, row-major so that a pivot is a row update over the rows that meet
// the entering column. A pivoting method ends exactly (to round-off) in finitely many
// pivots, or on a ray: no blocking row, which for the matrices of frictional contact
// means the method cannot finish, not a proof that no solution exists.
#pragma once
#include <Eigen/SparseCore>
#include <vector>

namespace dem2d {

struct LemkeResult {
  bool solved = false;  // z0 left the basis, or ended at round-off from 0: (z, w) solves it
  bool ray = false;     // stopped on an entering column with no positive entry
  int pivots = 0;
  std::vector<double> z, w;
};

// Stops after max_pivots (then neither solved nor ray). M is square, q of its size.
LemkeResult lexicolemke(const Eigen::SparseMatrix<double>& M, const std::vector<double>& q,
                        int max_pivots);

}  // namespace dem2d
