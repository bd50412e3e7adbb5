#include "newton_core.hpp"

#include <Eigen/KLUSupport>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "natural_map.hpp"

namespace dem2d {

namespace {

using ColMatrix = Eigen::SparseMatrix<double>;
using RowIter = Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator;

// u = W r + q.
void velocities(const FcSystem& s, const std::vector<double>& r, std::vector<double>& u) {
  const Eigen::Map<const Eigen::VectorXd> rv(r.data(), static_cast<Eigen::Index>(r.size()));
  Eigen::Map<Eigen::VectorXd>(u.data(), static_cast<Eigen::Index>(u.size())).noalias() = s.W * rv;
  for (std::size_t e = 0; e < u.size(); ++e) u[e] += s.q[e];
}

// 1/2 sum_a |Phi_a / rho_a|^2; the linearisation too when `rows` is given.
double merit(const FcSystem& s, const std::vector<double>& rho, const std::vector<double>& r,
             const std::vector<double>& u, std::vector<NaturalMapRow>* rows) {
  double m = 0;
  for (std::size_t a = 0; a < s.mu.size(); ++a) {
    const NaturalMapRow row =
        natural_map(r[2 * a], r[2 * a + 1], u[2 * a], u[2 * a + 1], s.mu[a], rho[a]);
    m += (row.phi[0] * row.phi[0] + row.phi[1] * row.phi[1]) / (rho[a] * rho[a]);
    if (rows) (*rows)[a] = row;
  }
  return 0.5 * m;
}

bool finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// The regularised Newton step d: separated contacts d_a = -r_a, the others from
//   (A + B (W + eps Delta))_AA d_A = -Phi_A - (B W)_AS d_S,   Delta_a = W_nn,a I.
// False if the factorisation fails or d is not finite.
class StepSolver {
 public:
  bool solve(const FcSystem& s, const std::vector<NaturalMapRow>& rows,
             const std::vector<double>& wnn, double eps, const std::vector<double>& r,
             std::vector<double>& d) {
    const int m = static_cast<int>(rows.size());
    idx_.resize(m);
    int na = 0;
    for (int a = 0; a < m; ++a) idx_[a] = rows[a].regime == Regime::Separation ? -1 : na++;
    for (int a = 0; a < m; ++a)
      if (idx_[a] < 0) d[2 * a] = -r[2 * a], d[2 * a + 1] = -r[2 * a + 1];
    if (na == 0) return true;
    rhs_.assign(2 * na, 0.0);
    assemble(s, rows, wnn, eps, na, d);
    // SuiteSparse's KLU (BTF, AMD, partial pivoting): the same iterates as Eigen's
    // SparseLU with COLAMD on the dumped steps of a 40-disc run after fragmentation
    // (about 470 contacts), in 0.55x its time (reference_solver/README.md).
    // KLU's analysis (BTF, AMD ordering) reads the pattern only: while the regimes, and so
    // the pattern, stay as at the last iteration it is kept and only the values refactored.
    if (same_pattern(jac_)) {
      lu_.factorize(jac_);
      ++reused_;
    } else {
      lu_.compute(jac_);
      outer_.assign(jac_.outerIndexPtr(), jac_.outerIndexPtr() + jac_.outerSize() + 1);
      inner_.assign(jac_.innerIndexPtr(), jac_.innerIndexPtr() + jac_.nonZeros());
    }
    if (lu_.info() != Eigen::Success) return false;
    const Eigen::VectorXd x = lu_.solve(Eigen::Map<const Eigen::VectorXd>(rhs_.data(), 2 * na));
    for (int a = 0; a < m; ++a)
      if (idx_[a] >= 0) d[2 * a] = x[2 * idx_[a]], d[2 * a + 1] = x[2 * idx_[a] + 1];
    return finite(d);
  }
  int reused() const { return reused_; }
  int active() const {
    int n = 0;
    for (int i : idx_) n += i >= 0;
    return n;
  }

 private:
  std::vector<int> idx_;
  std::vector<double> rhs_;
  std::vector<int> row_start_, col_, mark_, next_;  // J by rows, while it is assembled
  std::vector<double> val_;
  ColMatrix jac_;  // the reduced Jacobian, assembled in place
  Eigen::KLU<ColMatrix> lu_;
  std::vector<int> outer_, inner_;  // the pattern lu_ was analysed for
  int reused_ = 0;

  // J and rhs_ by rows of J: row 2 ka + p sums its terms in the order A + eps Delta B,
  // then (B W) over W's rows 2a, 2a + 1 (that of Eigen's setFromTriplets, which this
  // replaced: the same bits), then goes to J's compressed columns by counting.
  void assemble(const FcSystem& s, const std::vector<NaturalMapRow>& rows,
                const std::vector<double>& wnn, double eps, int na, const std::vector<double>& d) {
    const int m = static_cast<int>(rows.size()), n = 2 * na;
    row_start_.assign(1, 0);
    col_.clear();
    val_.clear();
    mark_.assign(n, -1);  // where column c sits in the current row, if it is there
    auto add = [&](int c, double v) {
      if (mark_[c] >= row_start_.back()) {
        val_[mark_[c]] += v;
      } else {
        mark_[c] = static_cast<int>(col_.size());
        col_.push_back(c);
        val_.push_back(v);
      }
    };
    for (int a = 0; a < m; ++a) {
      const int ka = idx_[a];
      if (ka < 0) continue;
      const NaturalMapRow& row = rows[a];
      for (int p = 0; p < 2; ++p) {
        rhs_[2 * ka + p] = -row.phi[p];
        for (int c = 0; c < 2; ++c) {
          const double v = row.A[2 * p + c] + eps * wnn[a] * row.B[2 * p + c];
          if (v != 0) add(2 * ka + c, v);
        }
        // (B W)_ab: row q of W's block row a contributes B[p][q] W(2a+q, j).
        for (int q = 0; q < 2; ++q) {
          const double bv = row.B[2 * p + q];
          if (bv == 0) continue;
          for (RowIter e(s.W, 2 * a + q); e; ++e) {
            const int j = static_cast<int>(e.col()), kb = idx_[j / 2];
            if (kb >= 0)
              add(2 * kb + j % 2, bv * e.value());
            else
              rhs_[2 * ka + p] -= bv * e.value() * d[j];  // separated: d_j = -r_j
          }
        }
        row_start_.push_back(static_cast<int>(col_.size()));
      }
    }
    // Rows to columns: each column's rows come out in increasing order.
    const int nnz = static_cast<int>(col_.size());
    jac_.resize(n, n);
    jac_.resizeNonZeros(nnz);
    int* outer = jac_.outerIndexPtr();
    int* inner = jac_.innerIndexPtr();
    double* value = jac_.valuePtr();
    std::fill(outer, outer + n + 1, 0);
    for (int c : col_) ++outer[c + 1];
    for (int c = 0; c < n; ++c) outer[c + 1] += outer[c];
    next_.assign(outer, outer + n);
    for (int i = 0; i < n; ++i)
      for (int k = row_start_[i]; k < row_start_[i + 1]; ++k) {
        const int at = next_[col_[k]]++;
        inner[at] = i;
        value[at] = val_[k];
      }
  }

  bool same_pattern(const ColMatrix& j) const {
    return !outer_.empty() && lu_.info() == Eigen::Success &&
           outer_.size() == static_cast<std::size_t>(j.outerSize()) + 1 &&
           inner_.size() == static_cast<std::size_t>(j.nonZeros()) &&
           std::equal(outer_.begin(), outer_.end(), j.outerIndexPtr()) &&
           std::equal(inner_.begin(), inner_.end(), j.innerIndexPtr());
  }
};

}  // namespace

NewtonTry newton_try(const FcSystem& s, std::vector<double> r, const NewtonKnobs& k, int first,
                     int last, bool check_start, const ResidualFn& residual,
                     const SweepFn& sweeps, const std::atomic<bool>* cancel) {
  NewtonTry out;
  const int m = static_cast<int>(s.mu.size());
  const bool trace = std::getenv("DEM2D_TRACE") != nullptr;
  std::vector<double> wnn(m), rho(m);
  for (int a = 0; a < m; ++a) {
    wnn[a] = s.W.coeff(2 * a, 2 * a);
    if (!(wnn[a] > 0)) wnn[a] = 1.0;  // a contact no body can move: any scale will do
    rho[a] = k.gamma / wnn[a];
  }
  std::vector<double> u(2 * m), prev = r, d(2 * m), wd(2 * m), rt(2 * m), ut(2 * m);
  std::vector<NaturalMapRow> rows(m);
  NewtonResult& res = out.counts;
  double rres = residual(r);
  out.best = r;
  out.best_res = rres;
  velocities(s, r, u);
  double theta = merit(s, rho, r, u, &rows);
  out.finite = !check_start || (std::isfinite(rres) && std::isfinite(theta));
  double eps = std::clamp(k.reg_factor * rres, k.reg_min, k.reg_max);
  std::vector<double> history(1 + std::max(0, k.nonmonotone), theta);  // the last merits
  std::vector<double> best_at;  // best residual after each iteration (stall test)
  StepSolver step;
  out.last_iteration = first - 1;
  for (int it = first; out.finite && rres > k.tolerance && it <= last; ++it) {
    if (cancel && cancel->load(std::memory_order_relaxed)) {
      out.cancelled = true;
      break;
    }
    out.last_iteration = it;
    bool solved = step.solve(s, rows, wnn, eps, r, d);
    if (step.active() > 0) ++res.factorizations;
    // Nonmonotone Armijo backtracking (Grippo, Lampariello & Lucidi 1986): the reference
    // is the largest of the last merits, so a step may climb a kink the next one clears.
    double t = 1.0;
    bool accepted = false;
    if (solved) {
      Eigen::Map<Eigen::VectorXd>(wd.data(), 2 * m).noalias() =
          s.W * Eigen::Map<const Eigen::VectorXd>(d.data(), 2 * m);
      // A full step back to the previous iterate is a 2-cycle across a kink (two
      // regimes whose linearisations point at each other): start from half a step.
      if (it > 1) {
        double back = 0, dn = 0;
        for (int e = 0; e < 2 * m; ++e) {
          back += (r[e] + d[e] - prev[e]) * (r[e] + d[e] - prev[e]);
          dn += d[e] * d[e];
        }
        if (back <= 1e-6 * dn) t = 0.5, ++res.cycles;
      }
      const double ref = *std::max_element(history.begin(), history.end());
      for (int l = 0; l <= k.line_search_steps; ++l, t *= 0.5) {
        for (int e = 0; e < 2 * m; ++e) rt[e] = r[e] + t * d[e], ut[e] = u[e] + t * wd[e];
        if (merit(s, rho, rt, ut, nullptr) <= ref - 2.0 * k.armijo * t * theta) {
          accepted = true;
          break;
        }
      }
    }
    prev = r;
    if (accepted) {
      r.swap(rt);
    } else {
      // Fallback: Gauss-Seidel moves r off the point where Newton is stuck.
      ++res.line_search_failures;
      sweeps(r, k.fallback_sweeps);
      res.fallback_sweeps += k.fallback_sweeps;
    }
    velocities(s, r, u);  // afresh: no drift from the trial updates
    theta = merit(s, rho, r, u, &rows);
    history[it % history.size()] = theta;
    rres = residual(r);
    if (trace) {
      double r2 = 0;
      for (double x : r) r2 += x * x;
      std::fprintf(stderr,
                   "newton %d active %d reused %d eps %.2e step %.3g%s merit %.6e residual %.3e |r| %.6e\n",
                   it, step.active(), step.reused(), eps, accepted ? t : 0.0, solved ? "" : " (singular)", theta,
                   rres, std::sqrt(r2));
    }
    if (!std::isfinite(rres) || !std::isfinite(theta) || !finite(r)) {
      out.broke = true;  // the best is restored
      break;
    }
    if (rres < out.best_res) out.best_res = rres, out.best = r;
    // The damping follows the line search, as a trust region would: full steps relax it
    // (eps / 4, down to reg_min: the step tends to Newton's), short or failed steps
    // tighten it (x 4, x 16, up to reg_max: the step shrinks towards a damped Jacobi one).
    if (!accepted) eps = std::min(16.0 * eps, k.reg_max);
    else if (t == 1.0) eps = std::max(0.25 * eps, k.reg_min);
    else if (t <= 0.125) eps = std::min(4.0 * eps, k.reg_max);
    // Stall: the best residual has not halved over the last stall_window iterations
    // (a frictional jam: the impulses grow, the residual stays).
    best_at.push_back(out.best_res);
    const int n = static_cast<int>(best_at.size());
    if (k.stall_window > 0 && n > k.stall_window &&
        out.best_res > 0.5 * best_at[n - 1 - k.stall_window]) {
      out.stalled = true;
      break;
    }
  }
  out.r = std::move(r);
  out.rres = rres;
  return out;
}

// After iteration max(1, warm_iterations) (the test follows the iteration).
int cold_try_first(const NewtonKnobs& k) { return std::max(1, k.warm_iterations) + 1; }

namespace {
// From a warm start (r0 not zero), with restart_cold.
bool cold_try_follows(const NewtonKnobs& k, const std::vector<double>& r0) {
  return k.restart_cold && std::any_of(r0.begin(), r0.end(), [](double x) { return x != 0; });
}

// The try's iterate to return: its last one unless an earlier one had a smaller residual
// (also after a non-finite iterate).
void finish(NewtonTry& t) {
  if (!(t.rres <= t.best_res)) t.r = t.best, t.rres = t.best_res;
}
void add_counts(NewtonResult& a, const NewtonResult& b) {
  a.factorizations += b.factorizations;
  a.line_search_failures += b.line_search_failures;
  a.fallback_sweeps += b.fallback_sweeps;
  a.cycles += b.cycles;
}
}  // namespace

NewtonResult newton_iterate(const FcSystem& s, std::vector<double>& r, const NewtonKnobs& k,
                            const ResidualFn& residual, const SweepFn& sweeps,
                            const ColdTryFn& cold) {
  const auto t0 = std::chrono::steady_clock::now();
  // From a Gauss-Seidel iterate, once: restart cold on a stall or after warm_iterations.
  // Measured, the warm merit is small and its line search then refuses the large
  // excursions that build the big impulses of a stiff packing (2940: stalled warm,
  // converged cold in 43), while a good warm start converges in a few iterations (at
  // most 20 on the dumps).
  const bool may_restart = cold_try_follows(k, r);
  const int warm_end = cold_try_first(k) - 1;
  const int last_warm = may_restart ? std::min(warm_end, k.max_iterations) : k.max_iterations;
  NewtonTry w = newton_try(s, r, k, 1, last_warm, true, residual, sweeps);
  NewtonResult res = w.counts;
  res.finite = w.finite;
  res.iterations = w.last_iteration;
  const bool restart = may_restart && !w.broke &&
                       (w.stalled || w.last_iteration == warm_end);
  if (!restart) {
    finish(w);
    res.stalled = w.stalled;
    r = std::move(w.r);
    res.residual = w.rres;
  } else {
    // The cold try does not depend on the warm one: it may have run beside it (cold).
    const int first = w.last_iteration + 1;
    NewtonTry c = cold ? cold(first) : NewtonTry{};
    if (!cold || c.cancelled || c.r.empty())
      c = newton_try(s, std::vector<double>(r.size(), 0.0), k, first, k.max_iterations, false,
                     residual, sweeps);
    ++res.restarts;
    add_counts(res, c.counts);
    res.iterations = std::max(res.iterations, c.last_iteration);
    res.stalled = c.stalled;
    // As one run whose best iterate is kept across the restart (the warm one on a tie):
    // the cold try's last iterate if no iterate of either try was better, else the best.
    const bool last_is_best = c.rres <= c.best_res;
    finish(c);
    if (c.rres < w.best_res || (last_is_best && c.rres <= w.best_res)) {
      r = std::move(c.r);
      res.residual = c.rres;
    } else {
      r = std::move(w.best);
      res.residual = w.best_res;
    }
  }
  res.converged = res.finite && res.residual <= k.tolerance;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace dem2d
