#include "anderson.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "bipotential.hpp"

namespace dem2d {

template <class Imp>
void Anderson::start(int m, const Imp& c, const double* wn) {
  m_ = std::clamp(m, 0, kMaxMemory);
  count_ = head_ = 0;
  have_prev_ = false;
  if (!m_) return;
  const std::size_t nc = c.size();
  sw_.resize(nc);
  const std::size_t n2 = column_size(nc);
  x_.resize(n2);
  fprev_.resize(n2);
  gprev_.resize(n2);
  dF_.resize(static_cast<std::size_t>(m_) * n2);
  dG_.resize(static_cast<std::size_t>(m_) * n2);
  for (std::size_t a = 0; a < nc; ++a) {
    sw_[a] = std::sqrt(wn[a]);
    x_[column_n(a)] = c.rn(a);
    x_[column_n(a) + kLanes] = c.rt(a);
  }
}

namespace {
// Solves the k x k system A g = r (k <= 16) by Gaussian elimination with partial
// pivoting; false if singular or not finite.
bool small_solve(int k, double* A, double* r, double* g) {
  for (int p = 0; p < k; ++p) {
    int piv = p;
    for (int q = p + 1; q < k; ++q)
      if (std::fabs(A[q * k + p]) > std::fabs(A[piv * k + p])) piv = q;
    if (!(std::fabs(A[piv * k + p]) > 0)) return false;
    if (piv != p) {
      for (int j = 0; j < k; ++j) std::swap(A[p * k + j], A[piv * k + j]);
      std::swap(r[p], r[piv]);
    }
    for (int q = p + 1; q < k; ++q) {
      const double l = A[q * k + p] / A[p * k + p];
      for (int j = p; j < k; ++j) A[q * k + j] -= l * A[p * k + j];
      r[q] -= l * r[p];
    }
  }
  for (int p = k - 1; p >= 0; --p) {
    double s = r[p];
    for (int j = p + 1; j < k; ++j) s -= A[p * k + j] * g[j];
    g[p] = s / A[p * k + p];
    if (!std::isfinite(g[p])) return false;
  }
  return true;
}
}  // namespace

void AndersonSums::add(const AndersonSums& o, int n) {
  fn2 += o.fn2;
  self += o.self;
  gself += o.gself;
  rhs_new += o.rhs_new;
  for (int q = 0; q < n; ++q) {
    dots[q] += o.dots[q];
    gdots[q] += o.gdots[q];
    rhs[q] += o.rhs[q];
  }
}

template <class Imp>
void Anderson::step(Imp& c) {
  const std::size_t nc = c.size(), n2 = column_size(nc);
  const int m = m_, h = head_;
  // Columns other than the one being written that hold a difference.
  int others[kMaxMemory], no = 0;
  for (int p = 0; p < count_; ++p)
    if (p != h) others[no++] = p;
  double* Fh = dF_.data() + h * n2;
  double* Gh = dG_.data() + h * n2;
  // Pass 1: f = sqrt(W_nn) (G(x) - x), the new differences and their dot products, block
  // by block (split between the team), the blocks' sums then added in block order.
  blocks_.assign(std::max<std::size_t>(1, (nc + kBlock - 1) / kBlock), Sums{});
  for_blocks(c.team, blocks_.size(), [&](std::size_t blk) {
    Sums& S = blocks_[blk];
    std::size_t a = blk * kBlock;
    const std::size_t e = std::min(nc, a + kBlock);
    if constexpr (std::is_same_v<Imp, ViewImpulses>) {
      if (c.isa != Isa::Scalar) {  // whole lane blocks 4 slots at a time, the tail below
        const double *P[kMaxMemory], *Q[kMaxMemory];
        for (int q = 0; q < no; ++q) {
          P[q] = dF_.data() + others[q] * n2;
          Q[q] = dG_.data() + others[q] * n2;
        }
        const std::size_t e4 = a + (e - a) / kLanes * kLanes;
        anderson_first_avx2(c.v, a, e4, sw_.data(), x_.data(), fprev_.data(), gprev_.data(),
                            Fh, Gh, have_prev_, no, P, Q, S);
        a = e4;
      }
    }
    for (; a < e; ++a) {
      const std::size_t e = column_n(a), f = e + kLanes;  // the slot's n and t entries
      const double gn = c.rn(a), gt = c.rt(a), s = sw_[a];
      const double fn = s * (gn - x_[e]), ft = s * (gt - x_[f]);
      S.fn2 += fn * fn + ft * ft;
      if (have_prev_) {
        const double Fn = fn - fprev_[e], Ft = ft - fprev_[f];
        const double Gn = gn - gprev_[e], Gt = gt - gprev_[f], w = s * s;
        Fh[e] = Fn;
        Fh[f] = Ft;
        Gh[e] = Gn;
        Gh[f] = Gt;
        S.self += Fn * Fn + Ft * Ft;
        S.gself += w * (Gn * Gn + Gt * Gt);
        S.rhs_new += Fn * fn + Ft * ft;
        for (int q = 0; q < no; ++q) {
          const double* P = dF_.data() + others[q] * n2;
          const double* Q = dG_.data() + others[q] * n2;
          S.dots[q] += P[e] * Fn + P[f] * Ft;
          S.gdots[q] += w * (Q[e] * Gn + Q[f] * Gt);
          S.rhs[q] += P[e] * fn + P[f] * ft;
        }
      }
      fprev_[e] = fn;
      fprev_[f] = ft;
      gprev_[e] = gn;
      gprev_[f] = gt;
    }
  });
  Sums t = blocks_[0];
  for (std::size_t blk = 1; blk < blocks_.size(); ++blk) t.add(blocks_[blk], no);
  const double fn2 = t.fn2, self = t.self, gself = t.gself, rhs_new = t.rhs_new;
  const double *dots = t.dots, *gdots = t.gdots, *rhs = t.rhs;
  const double fnorm = std::sqrt(fn2);
  int k = 0;
  int cols[kMaxMemory];
  double A[kMaxMemory * kMaxMemory], r[kMaxMemory], gam[kMaxMemory];
  if (have_prev_ && fnorm > 2.0 * fnorm_prev_) {
    count_ = head_ = 0;  // the regimes changed: the old differences describe another map
  } else if (have_prev_ && self > 0) {
    for (int q = 0; q < no; ++q) {
      gram_[others[q] * m + h] = gram_[h * m + others[q]] = dots[q];
      gramg_[others[q] * m + h] = gramg_[h * m + others[q]] = gdots[q];
    }
    gram_[h * m + h] = self;
    gramg_[h * m + h] = gself;
    // Least squares over the stored columns: normal equations, Tikhonov-regularised
    // relative to the trace (columns nearly parallel once the iteration converges).
    for (int q = 0; q < no; ++q) cols[k++] = others[q];
    cols[k++] = h;
    double tr = 0;
    for (int p = 0; p < k; ++p) {
      for (int q = 0; q < k; ++q) A[p * k + q] = gram_[cols[p] * m + cols[q]];
      r[p] = p < no ? rhs[p] : rhs_new;
      tr += A[p * k + p];
    }
    for (int p = 0; p < k; ++p) A[p * k + p] += 1e-10 * tr;
    if (!small_solve(k, A, r, gam)) k = 0;
    double step2 = 0;  // |dG gamma|^2 = gamma^T <dG, dG> gamma
    for (int p = 0; p < k; ++p)
      for (int q = 0; q < k; ++q) step2 += gam[p] * gramg_[cols[p] * m + cols[q]] * gam[q];
    if (!(step2 <= kMaxStep * kMaxStep * fn2)) k = 0;
    count_ = std::min(count_ + 1, m);
    head_ = (h + 1) % m;
  }
  have_prev_ = true;
  fnorm_prev_ = fnorm;
  // Pass 2: x+ = G(x) - dG gamma, projected on the cone, and the bodies moved with it
  // (per slot: split between the team by the adapter, Imp::each; the coloured view's
  // lane blocks 4 slots at a time with AVX2, the same bits).
  auto one = [&](std::size_t a) {
    const std::size_t e = column_n(a), f = e + kLanes;
    const double gn = c.rn(a), gt = c.rt(a);
    double xn = gn, xt = gt;
    for (int p = 0; p < k; ++p) {
      const double* G = dG_.data() + cols[p] * n2;
      xn -= gam[p] * G[e];
      xt -= gam[p] * G[f];
    }
    if (k) {
      double pn, pt;
      project_cone(xn, xt, c.friction(a), pn, pt);
      if (pn != gn || pt != gt) c.set(a, pn, pt);
    }
    x_[e] = c.rn(a);
    x_[f] = c.rt(a);
  };
  if constexpr (std::is_same_v<Imp, ViewImpulses>) {
    if (k && c.isa != Isa::Scalar) {
      const double* G[kMaxMemory];
      for (int p = 0; p < k; ++p) G[p] = dG_.data() + cols[p] * n2;
      c.each_block([&](std::size_t b0, std::size_t b1) {
        anderson_lanes_avx2(c.v, b0, b1, k, G, gam, x_.data());
      }, one);
      return;
    }
  }
  c.each(one);
}

template void Anderson::start(int, const TableImpulses&, const double*);
template void Anderson::start(int, const ViewImpulses&, const double*);
template void Anderson::step(ViewImpulses&);
template void Anderson::step(TableImpulses&);
template void Anderson::start(int, const VectorImpulses&, const double*);
template void Anderson::step(VectorImpulses&);

}  // namespace dem2d
