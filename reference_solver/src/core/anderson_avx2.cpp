// Anderson's two passes (anderson.cpp) on the coloured view, 4 slots at a time in AVX2
// registers. First: f = sqrt(W_nn) (G(x) - x), the differences, and the dot products,
// whose terms are formed 4 at a time and added slot by slot in slot order. Second:
// x+ = G(x) - dG gamma, projected on the Coulomb cone (bipotential.hpp project_cone),
// pushed into the bodies of the slots where it changed (ViewImpulses::set), then kept as
// the next iterate. The scalar passes' IEEE operations in their order, no FMA, and a lane
// that does not change writes nothing: the same bits.
#include <immintrin.h>

#include <array>
#include <utility>

#include "anderson.hpp"
#include "lanes_avx2.hpp"

namespace dem2d {

namespace {
// A block's components in Anderson's columns (anderson.hpp column_n): n, then t.
__attribute__((target("avx2"), always_inline)) inline void split(const double* p, __m256d& n,
                                                                 __m256d& t) {
  n = _mm256_loadu_pd(p);
  t = _mm256_loadu_pd(p + kLanes);
}
__attribute__((target("avx2"), always_inline)) inline void join(__m256d n, __m256d t, double* p) {
  _mm256_storeu_pd(p, n);
  _mm256_storeu_pd(p + kLanes, t);
}

// Bit l of `bits` -> lane l all ones.
__attribute__((target("avx2"), always_inline)) inline __m256d lanes(unsigned bits) {
  return _mm256_castsi256_pd(_mm256_cmpgt_epi64(
      _mm256_and_si256(_mm256_set1_epi64x(bits), _mm256_setr_epi64x(1, 2, 4, 8)),
      _mm256_setzero_si256()));
}

// Rows of the bodies at byte offsets o[l], each lane l of mask m moved by (dx, dy, dw).
__attribute__((target("avx2"), always_inline)) inline void move(char* vb, const std::int32_t* o,
                                                                __m256d m, __m256d dx, __m256d dy,
                                                                __m256d dw, bool add) {
  __m256d vx, vy, w;
  load_rows(vb, o, vx, vy, w);
  const __m256d nx = add ? _mm256_add_pd(vx, dx) : _mm256_sub_pd(vx, dx);
  const __m256d ny = add ? _mm256_add_pd(vy, dy) : _mm256_sub_pd(vy, dy);
  store_rows(vb, o, static_cast<unsigned>(_mm256_movemask_pd(m)), _mm256_blendv_pd(vx, nx, m),
             _mm256_blendv_pd(vy, ny, m), _mm256_blendv_pd(w, _mm256_sub_pd(w, dw), m));
}


}  // namespace

namespace {
// acc += S0, += S1, += S2, += S3 lane by lane, where S_l holds slot l's term of the four
// sums a, b, c, d: each lane of acc is one sum added slot by slot in slot order (what
// add_in_slot_order does for one sum), four sums at a time and in registers.
__attribute__((target("avx2"), always_inline)) inline void add4_in_slot_order(
    __m256d& acc, __m256d a, __m256d b, __m256d c, __m256d d) {
  const __m256d t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b);
  const __m256d t2 = _mm256_unpacklo_pd(c, d), t3 = _mm256_unpackhi_pd(c, d);
  acc = _mm256_add_pd(acc, _mm256_permute2f128_pd(t0, t2, 0x20));
  acc = _mm256_add_pd(acc, _mm256_permute2f128_pd(t1, t3, 0x20));
  acc = _mm256_add_pd(acc, _mm256_permute2f128_pd(t0, t2, 0x31));
  acc = _mm256_add_pd(acc, _mm256_permute2f128_pd(t1, t3, 0x31));
}

// Pass 1 with NO other columns known at compile time (their accumulators then stay in
// registers): [fn2 self gself rhs_new] in one register, [dots gdots rhs 0] of column q in
// another. Without a previous residual only fn2 is summed (add_in_slot_order).
template <int NO>
__attribute__((target("avx2"))) void first_pass(
    const ContactView& v, std::size_t a0, std::size_t a1, const double* sw, const double* x,
    double* fprev, double* gprev, double* Fh, double* Gh, bool prev, const double* const* P,
    const double* const* Q, AndersonSums& S) {
  const __m256d zero = _mm256_setzero_pd();
  __m256d own = _mm256_setr_pd(S.fn2, S.self, S.gself, S.rhs_new);
  __m256d col[NO > 0 ? NO : 1];
  for (int q = 0; q < NO; ++q) col[q] = _mm256_setr_pd(S.dots[q], S.gdots[q], S.rhs[q], 0.0);
  double fn2 = S.fn2;
  for (std::size_t a = a0; a < a1; a += kLanes) {
    const LaneBlock& B = v.blk[a / kLanes];
    const std::size_t e = 2 * a;
    const __m256d gn = _mm256_load_pd(B.rn), gt = _mm256_load_pd(B.rt), s = _mm256_loadu_pd(sw + a);
    __m256d xn, xt;
    split(x + e, xn, xt);
    const __m256d fn = _mm256_mul_pd(s, _mm256_sub_pd(gn, xn));
    const __m256d ft = _mm256_mul_pd(s, _mm256_sub_pd(gt, xt));
    const __m256d f2 = _mm256_add_pd(_mm256_mul_pd(fn, fn), _mm256_mul_pd(ft, ft));
    if (prev) {
      __m256d pn, pt, qn, qt;
      split(fprev + e, pn, pt);
      split(gprev + e, qn, qt);
      const __m256d Fn = _mm256_sub_pd(fn, pn), Ft = _mm256_sub_pd(ft, pt);
      const __m256d Gn = _mm256_sub_pd(gn, qn), Gt = _mm256_sub_pd(gt, qt), w = _mm256_mul_pd(s, s);
      join(Fn, Ft, Fh + e);
      join(Gn, Gt, Gh + e);
      add4_in_slot_order(own, f2, _mm256_add_pd(_mm256_mul_pd(Fn, Fn), _mm256_mul_pd(Ft, Ft)),
                         _mm256_mul_pd(w, _mm256_add_pd(_mm256_mul_pd(Gn, Gn), _mm256_mul_pd(Gt, Gt))),
                         _mm256_add_pd(_mm256_mul_pd(Fn, fn), _mm256_mul_pd(Ft, ft)));
      for (int q = 0; q < NO; ++q) {
        __m256d p0, p1, g0, g1;
        split(P[q] + e, p0, p1);
        split(Q[q] + e, g0, g1);
        add4_in_slot_order(col[q], _mm256_add_pd(_mm256_mul_pd(p0, Fn), _mm256_mul_pd(p1, Ft)),
                           _mm256_mul_pd(w, _mm256_add_pd(_mm256_mul_pd(g0, Gn), _mm256_mul_pd(g1, Gt))),
                           _mm256_add_pd(_mm256_mul_pd(p0, fn), _mm256_mul_pd(p1, ft)), zero);
      }
    } else {
      add_in_slot_order(fn2, f2);
    }
    join(fn, ft, fprev + e);
    join(gn, gt, gprev + e);
  }
  alignas(32) double o[4];
  _mm256_store_pd(o, own);
  if (prev) {
    S.fn2 = o[0];
    S.self = o[1];
    S.gself = o[2];
    S.rhs_new = o[3];
    for (int q = 0; q < NO; ++q) {
      _mm256_store_pd(o, col[q]);
      S.dots[q] = o[0];
      S.gdots[q] = o[1];
      S.rhs[q] = o[2];
    }
  } else {
    S.fn2 = fn2;
  }
}

template <std::size_t... N>
constexpr auto first_passes(std::index_sequence<N...>) {
  using F = decltype(&first_pass<0>);
  return std::array<F, sizeof...(N)>{&first_pass<static_cast<int>(N)>...};
}
}  // namespace

void anderson_first_avx2(const ContactView& v, std::size_t a0, std::size_t a1, const double* sw,
                         const double* x, double* fprev, double* gprev, double* Fh, double* Gh,
                         bool prev, int no, const double* const* P, const double* const* Q,
                         AndersonSums& S) {
  static constexpr auto pass = first_passes(std::make_index_sequence<AndersonSums::kMax>{});
  pass[no](v, a0, a1, sw, x, fprev, gprev, Fh, Gh, prev, P, Q, S);
}

__attribute__((target("avx2"))) void anderson_lanes_avx2(ContactView& v, std::size_t b0,
                                                         std::size_t b1, int k,
                                                         const double* const* dG,
                                                         const double* gamma, double* x) {
  char* vb = reinterpret_cast<char*>(v.v.data());
  for (std::size_t g = b0; g < b1; ++g) {
    LaneBlock& B = v.blk[g];
    const std::size_t e = 2 * kLanes * g;  // the block's first entry in the columns
    const __m256d gn = _mm256_load_pd(B.rn), gt = _mm256_load_pd(B.rt);
    __m256d xn = gn, xt = gt;
    for (int p = 0; p < k; ++p) {
      __m256d Gn, Gt;
      split(dG[p] + e, Gn, Gt);
      const __m256d gp = _mm256_set1_pd(gamma[p]);
      xn = _mm256_sub_pd(xn, _mm256_mul_pd(gp, Gn));
      xt = _mm256_sub_pd(xt, _mm256_mul_pd(gp, Gt));
    }
    __m256d pn, pt;
    project_cone_avx2(xn, xt, _mm256_load_pd(B.mu), pn, pt);
    const __m256d changed = _mm256_or_pd(_mm256_cmp_pd(pn, gn, _CMP_NEQ_UQ),
                                         _mm256_cmp_pd(pt, gt, _CMP_NEQ_UQ));
    const int ch = _mm256_movemask_pd(changed);
    if (ch) {  // ViewImpulses::set on the lanes that changed: j gains, i loses
      const __m256d dn = _mm256_sub_pd(pn, gn), dt = _mm256_sub_pd(pt, gt);
      const __m256d nx = _mm256_load_pd(B.nx), ny = _mm256_load_pd(B.ny);
      const __m256d px = _mm256_sub_pd(_mm256_mul_pd(dn, nx), _mm256_mul_pd(dt, ny));
      const __m256d py = _mm256_add_pd(_mm256_mul_pd(dn, ny), _mm256_mul_pd(dt, nx));
      const unsigned wj = (B.writes >> 4) & static_cast<unsigned>(ch), wi = B.writes & static_cast<unsigned>(ch);
      if (wj) {
        const __m256d mj = _mm256_load_pd(B.imj);
        move(vb, B.oj, lanes(wj), _mm256_mul_pd(mj, px), _mm256_mul_pd(mj, py),
             _mm256_mul_pd(_mm256_load_pd(B.iIj), dt), true);
      }
      if (wi) {
        const __m256d mi = _mm256_load_pd(B.imi);
        move(vb, B.oi, lanes(wi), _mm256_mul_pd(mi, px), _mm256_mul_pd(mi, py),
             _mm256_mul_pd(_mm256_load_pd(B.iIi), dt), false);
      }
      _mm256_store_pd(B.rn, _mm256_blendv_pd(gn, pn, changed));
      _mm256_store_pd(B.rt, _mm256_blendv_pd(gt, pt, changed));
    }
    join(_mm256_load_pd(B.rn), _mm256_load_pd(B.rt), x + e);
  }
}

}  // namespace dem2d
