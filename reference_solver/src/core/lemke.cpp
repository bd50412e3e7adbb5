#include "lemke.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cfloat>
#include <cmath>

namespace dem2d {

namespace {

using Tableau = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Pivot on (row, col): the row is scaled to a 1 in col, every other row that meets col
// loses its entry there. The pivot row is applied through its non-zeros while it is sparse
// (early pivots touch a few contacts), densely once it has filled in.
void pivot(Tableau& A, int row, int col, std::vector<int>& nz) {
  const int cols = static_cast<int>(A.cols());
  double* pr = A.row(row).data();
  const double inv = 1.0 / pr[col];
  nz.clear();
  for (int j = 0; j < cols; ++j)
    if (pr[j] != 0.0) {
      pr[j] *= inv;
      nz.push_back(j);
    }
  pr[col] = 1.0;
  const bool sparse = nz.size() * 2 < static_cast<std::size_t>(cols);
  for (int i = 0; i < A.rows(); ++i) {
    if (i == row) continue;
    double* ri = A.row(i).data();
    const double t = ri[col];
    if (t == 0.0) continue;
    if (sparse)
      for (int j : nz) ri[j] -= t * pr[j];
    else
      A.row(i).noalias() -= t * A.row(row);
    ri[col] = 0.0;
  }
}

}  // namespace

LemkeResult lexicolemke(const Eigen::SparseMatrix<double>& M, const std::vector<double>& q,
                        int max_pivots) {
  const int n = static_cast<int>(q.size());
  LemkeResult res;
  res.z.assign(n, 0.0);
  res.w = q;
  if (std::all_of(q.begin(), q.end(), [](double v) { return v >= 0.0; })) {
    res.solved = true;  // z = 0, w = q
    return res;
  }
  // Columns: 0 q | 1..n w (I) | n+1 z0 (-d) | n+2..2n+1 z (-M); a variable is named by its
  // column, and w_i (i + 1) and z_i (n + 2 + i) are each other's complement.
  const int z0 = n + 1;
  Tableau A = Tableau::Zero(n, 2 * n + 2);
  double max_m = 0.0;
  for (int k = 0; k < M.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(M, k); it; ++it) {
      A(it.row(), n + 2 + it.col()) = -it.value();
      max_m = std::max(max_m, std::fabs(it.value()));
    }
  for (int i = 0; i < n; ++i) {
    A(i, 0) = q[i];
    A(i, 1 + i) = 1.0;
    A(i, z0) = -1.0;
  }
  // Ties are decided on the rows of B^-1 (columns 1..n), entries below this count as 0.
  const double tol = max_m * DBL_EPSILON;
  std::vector<int> basis(n), nz, ties;
  for (int i = 0; i < n; ++i) basis[i] = 1 + i;

  // z0 enters at the most negative q (lexicographically least row on a tie).
  int block = 0;
  for (int i = 1; i < n; ++i) {
    if (A(i, 0) < A(block, 0)) {
      block = i;
    } else if (A(i, 0) == A(block, 0)) {
      for (int j = 1; j <= n; ++j) {
        const double d = A(block, j) - A(i, j);
        if (d < 0) break;
        if (d > 0) {
          block = i;
          break;
        }
      }
    }
  }
  pivot(A, block, z0, nz);
  int leaving = basis[block];
  basis[block] = z0;

  while (res.pivots < max_pivots) {
    ++res.pivots;
    const int drive = leaving < z0 ? leaving + z0 : leaving - z0;  // the complement enters
    // Minimum ratio q_i / A_i,drive over A_i,drive > 0; ties by the lexicographic rule on
    // the rows of B^-1 scaled the same way.
    double ratio = HUGE_VAL;
    block = -1;
    ties.clear();
    for (int i = 0; i < n; ++i) {
      const double a = A(i, drive);
      if (!(a > 0.0)) continue;
      const double r = A(i, 0) / a;
      if (r > ratio) continue;
      if (r < ratio) {
        ratio = r;
        block = i;
        ties.clear();
      } else {
        ties.push_back(i);
      }
    }
    if (block < 0) {
      res.ray = true;
      break;
    }
    for (int v : ties) {
      const double pv = A(v, drive), pb = A(block, drive);
      for (int j = 1; j <= n; ++j) {
        const double b = A(block, j), c = A(v, j);
        double d;  // sign of b / pb - c / pv
        if (std::fabs(b) < tol) {
          if (std::fabs(c) < tol) continue;
          d = -c;
        } else if (std::fabs(c) < tol) {
          d = b;
        } else {
          d = b * pv - c * pb;
          if (std::fabs(d) <= tol) continue;
        }
        if (d > 0) block = v;
        break;
      }
    }
    const bool done = basis[block] == z0;
    pivot(A, block, drive, nz);
    leaving = basis[block];
    basis[block] = drive;
    if (done) {
      res.solved = true;
      break;
    }
  }
  // A degenerate end: the entering column has no positive entry while z0, still basic,
  // is at round-off from zero (seen on dumped oedometer steps: z0 <= 4.7e-12 max|q|, where
  // an exact tie would have let it leave). At z0 = 0 the basic point solves the LCP.
  if (!res.solved) {
    double zv = 0, qmax = 0;
    for (int i = 0; i < n; ++i) {
      if (basis[i] == z0) zv = A(i, 0);
      qmax = std::max(qmax, std::fabs(q[i]));
    }
    res.solved = std::fabs(zv) <= 1e-9 * qmax;
  }
  // The basic variables take the tableau's q column; the others are 0.
  res.z.assign(n, 0.0);
  res.w.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    const int v = basis[i];
    if (v < z0) res.w[v - 1] = A(i, 0);
    else if (v > z0) res.z[v - z0 - 1] = A(i, 0);
  }
  return res;
}

}  // namespace dem2d
