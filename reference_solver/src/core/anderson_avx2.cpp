// Anderson's two passes (anderson.cpp) on the coloured view, 4 slots at a time in AVX2
// registers. First: f = sqrt(W_nn) (G(x) - x), the differences, and the dot products,
// whose terms are formed 4 at a time and added slot by slot in slot order. Second:
// x+ = G(x) - dG gamma, projected on the Coulomb cone (bipotential.hpp project_cone),
// pushed into the bodies of the slots where it changed (ViewImpulses::set), then kept as
// the next iterate. The scalar passes' IEEE operations in their order, no FMA, and a lane
// that does not change writes nothing: the same bits.
#include <immintrin.h>

#include "anderson.hpp"
#include "lanes_avx2.hpp"

namespace dem2d {

namespace {
// [n0 t0 n1 t1], [n2 t2 n3 t3] -> [n0 n1 n2 n3], [t0 t1 t2 t3] and back.
__attribute__((target("avx2"), always_inline)) inline void split(const double* p, __m256d& n,
                                                                 __m256d& t) {
  const __m256d a = _mm256_loadu_pd(p), b = _mm256_loadu_pd(p + 4);
  n = _mm256_permute4x64_pd(_mm256_unpacklo_pd(a, b), 0xD8);
  t = _mm256_permute4x64_pd(_mm256_unpackhi_pd(a, b), 0xD8);
}
__attribute__((target("avx2"), always_inline)) inline void join(__m256d n, __m256d t, double* p) {
  const __m256d lo = _mm256_unpacklo_pd(n, t), hi = _mm256_unpackhi_pd(n, t);
  _mm256_storeu_pd(p, _mm256_permute2f128_pd(lo, hi, 0x20));
  _mm256_storeu_pd(p + 4, _mm256_permute2f128_pd(lo, hi, 0x31));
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
  auto P = [vb](std::int32_t off) { return reinterpret_cast<double*>(vb + off); };
  __m256d vx, vy, w, r0, r1, r2, r3;
  transpose(_mm256_loadu_pd(P(o[0])), _mm256_loadu_pd(P(o[1])), _mm256_loadu_pd(P(o[2])),
            _mm256_loadu_pd(P(o[3])), vx, vy, w);
  const __m256d nx = add ? _mm256_add_pd(vx, dx) : _mm256_sub_pd(vx, dx);
  const __m256d ny = add ? _mm256_add_pd(vy, dy) : _mm256_sub_pd(vy, dy);
  untranspose(_mm256_blendv_pd(vx, nx, m), _mm256_blendv_pd(vy, ny, m),
              _mm256_blendv_pd(w, _mm256_sub_pd(w, dw), m), r0, r1, r2, r3);
  const int bits = _mm256_movemask_pd(m);
  if (bits & 1) _mm256_storeu_pd(P(o[0]), r0);
  if (bits & 2) _mm256_storeu_pd(P(o[1]), r1);
  if (bits & 4) _mm256_storeu_pd(P(o[2]), r2);
  if (bits & 8) _mm256_storeu_pd(P(o[3]), r3);
}


}  // namespace

__attribute__((target("avx2"))) void anderson_first_avx2(
    const ContactView& v, std::size_t a0, std::size_t a1, const double* sw, const double* x,
    double* fprev, double* gprev, double* Fh, double* Gh, bool prev, int no,
    const double* const* P, const double* const* Q, AndersonSums& S) {
  AndersonSums t = S;  // in locals: the stores below cannot alias them
  for (std::size_t a = a0; a < a1; a += kLanes) {
    const LaneBlock& B = v.blk[a / kLanes];
    const std::size_t e = 2 * a;
    const __m256d gn = _mm256_load_pd(B.rn), gt = _mm256_load_pd(B.rt), s = _mm256_loadu_pd(sw + a);
    __m256d xn, xt;
    split(x + e, xn, xt);
    const __m256d fn = _mm256_mul_pd(s, _mm256_sub_pd(gn, xn));
    const __m256d ft = _mm256_mul_pd(s, _mm256_sub_pd(gt, xt));
    add_in_slot_order(t.fn2, _mm256_add_pd(_mm256_mul_pd(fn, fn), _mm256_mul_pd(ft, ft)));
    if (prev) {
      __m256d pn, pt, qn, qt;
      split(fprev + e, pn, pt);
      split(gprev + e, qn, qt);
      const __m256d Fn = _mm256_sub_pd(fn, pn), Ft = _mm256_sub_pd(ft, pt);
      const __m256d Gn = _mm256_sub_pd(gn, qn), Gt = _mm256_sub_pd(gt, qt), w = _mm256_mul_pd(s, s);
      join(Fn, Ft, Fh + e);
      join(Gn, Gt, Gh + e);
      add_in_slot_order(t.self, _mm256_add_pd(_mm256_mul_pd(Fn, Fn), _mm256_mul_pd(Ft, Ft)));
      add_in_slot_order(t.gself, _mm256_mul_pd(w, _mm256_add_pd(_mm256_mul_pd(Gn, Gn), _mm256_mul_pd(Gt, Gt))));
      add_in_slot_order(t.rhs_new, _mm256_add_pd(_mm256_mul_pd(Fn, fn), _mm256_mul_pd(Ft, ft)));
      for (int q = 0; q < no; ++q) {
        __m256d p0, p1, g0, g1;
        split(P[q] + e, p0, p1);
        split(Q[q] + e, g0, g1);
        add_in_slot_order(t.dots[q], _mm256_add_pd(_mm256_mul_pd(p0, Fn), _mm256_mul_pd(p1, Ft)));
        add_in_slot_order(t.gdots[q], _mm256_mul_pd(w, _mm256_add_pd(_mm256_mul_pd(g0, Gn), _mm256_mul_pd(g1, Gt))));
        add_in_slot_order(t.rhs[q], _mm256_add_pd(_mm256_mul_pd(p0, fn), _mm256_mul_pd(p1, ft)));
      }
    }
    join(fn, ft, fprev + e);
    join(gn, gt, gprev + e);
  }
  S = t;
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
