// The lanes of contact_kernel.cpp, 8 contacts at a time in AVX-512 registers: two lane
// blocks of one colour side by side, the AVX2 lanes' operations (contact_kernel_avx2.cpp)
// on twice the width, the regimes picked with mask registers instead of blends. The same
// IEEE operations in the same order (no FMA: -ffp-contract=off), so the same bits.
// Measured (bench-step, 9 021 contacts, plain Gauss-Seidel, median of 5): 13.0 ns per
// contact per sweep against 16.9 with the AVX2 lanes.
#include <immintrin.h>

#include "contact_kernel.hpp"
#include "lanes_avx2.hpp"

// GCC 12's insert/extract intrinsics start from _mm512_undefined_pd() and warn that it is
// uninitialised (GCC bug 105593, fixed in 13): the lanes it stands for are all overwritten.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace dem2d {

void colour_avx2(ContactView& v, std::size_t begin, std::size_t end, bool sums, bool frozen,
                 double* gd, double* gr);

// (A namespace of its own: a unity build joins this file's anonymous namespace with the
// AVX2 lanes'.)
namespace x8 {
#define DEM2D_AVX512 __attribute__((target("avx512f,avx512dq"), always_inline)) inline

// A field of the blocks A (lanes 0-3) and B (lanes 4-7).
DEM2D_AVX512 __m512d both(const double* a, const double* b) {
  return _mm512_insertf64x4(_mm512_zextpd256_pd512(_mm256_load_pd(a)), _mm256_load_pd(b), 1);
}
DEM2D_AVX512 __m512d both(__m256d a, __m256d b) {
  return _mm512_insertf64x4(_mm512_zextpd256_pd512(a), b, 1);
}
DEM2D_AVX512 __m256d lo(__m512d x) { return _mm512_castpd512_pd256(x); }
DEM2D_AVX512 __m256d hi(__m512d x) { return _mm512_extractf64x4_pd(x, 1); }

// The 8 lanes' constant fields, read once per sweep of the pair.
struct Fields {
  __m512d wn, wt, rn0, rt0, mu, g, inv, sfix;
};

struct alignas(64) Parked {
  __m512d vix, viy, wi, vjx, vjy, wj;
};

DEM2D_AVX512 void gather(const char* vb, const LaneBlock& A, const LaneBlock& B, Parked& p,
                         __m512d& un, __m512d& ut) {
  const __m512d sign = _mm512_set1_pd(-0.0);
  __m256d ax, ay, aw, bx, by, bw;
  load_rows(vb, A.oi, ax, ay, aw);
  load_rows(vb, B.oi, bx, by, bw);
  const __m512d vix = both(ax, bx), viy = both(ay, by), wi = both(aw, bw);
  load_rows(vb, A.oj, ax, ay, aw);
  load_rows(vb, B.oj, bx, by, bw);
  const __m512d vjx = both(ax, bx), vjy = both(ay, by), wj = both(aw, bw);
  const __m512d nx = both(A.nx, B.nx), ny = both(A.ny, B.ny);
  const __m512d dvx = _mm512_sub_pd(vjx, vix), dvy = _mm512_sub_pd(vjy, viy);
  const __m512d tx = _mm512_xor_pd(ny, sign);
  un = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dvx, nx), _mm512_mul_pd(dvy, ny)),
                     both(A.shift, B.shift));
  ut = _mm512_add_pd(
      _mm512_sub_pd(_mm512_sub_pd(_mm512_add_pd(_mm512_mul_pd(dvx, tx), _mm512_mul_pd(dvy, nx)),
                                  _mm512_mul_pd(both(A.rj, B.rj), wj)),
                    _mm512_mul_pd(both(A.ri, B.ri), wi)),
      both(A.shift_t, B.shift_t));
  p = Parked{vix, viy, wi, vjx, vjy, wj};
}

// One predictor-corrector step of the bipotential on the 8 lanes (bipotential.hpp).
DEM2D_AVX512 void local_step(const Fields& F, bool first, bool frozen, __m512d un, __m512d ut,
                             __m512d& rn, __m512d& rt) {
  const __m512d sign = _mm512_set1_pd(-0.0), zero = _mm512_setzero_pd();
  __m512d uhn = un, uht = ut;
  if (!first) {
    uhn = _mm512_add_pd(un, _mm512_mul_pd(F.wn, _mm512_sub_pd(rn, F.rn0)));
    uht = _mm512_add_pd(ut, _mm512_mul_pd(F.wt, _mm512_sub_pd(rt, F.rt0)));
  }
  const __m512d s = frozen ? F.sfix : _mm512_mul_pd(F.mu, _mm512_andnot_pd(sign, uht));
  const __m512d tn = _mm512_sub_pd(rn, _mm512_mul_pd(F.g, _mm512_add_pd(uhn, s)));
  const __m512d tt = _mm512_sub_pd(rt, _mm512_mul_pd(F.g, uht));
  const __m512d at = _mm512_andnot_pd(sign, tt);
  const __m512d mat = _mm512_mul_pd(F.mu, at);
  const __m512d rns = _mm512_mul_pd(_mm512_add_pd(tn, mat), F.inv);
  const __m512d rts = _mm512_or_pd(_mm512_andnot_pd(sign, _mm512_mul_pd(F.mu, rns)),
                                   _mm512_and_pd(sign, tt));
  const __mmask8 sep = _mm512_cmp_pd_mask(mat, _mm512_xor_pd(tn, sign), _CMP_LE_OQ);
  const __mmask8 stick = _mm512_cmp_pd_mask(at, _mm512_mul_pd(F.mu, tn), _CMP_LE_OQ);
  rn = _mm512_mask_blend_pd(sep, _mm512_mask_blend_pd(stick, rns, tn), zero);
  rt = _mm512_mask_blend_pd(sep, _mm512_mask_blend_pd(stick, rts, tt), zero);
}

DEM2D_AVX512 void scatter(char* vb, LaneBlock& A, LaneBlock& B, const Parked& p, const Fields& F,
                          __m512d rn, __m512d rt, bool sums, double* gd, double* gr) {
  const __m512d dn = _mm512_sub_pd(rn, F.rn0), dt = _mm512_sub_pd(rt, F.rt0);
  if (sums) {  // per block of 4, as the AVX2 lanes: (d0 + d1) + (d2 + d3)
    alignas(64) double d[8], r[8];
    _mm512_store_pd(d, _mm512_add_pd(_mm512_mul_pd(dn, dn), _mm512_mul_pd(dt, dt)));
    _mm512_store_pd(r, _mm512_add_pd(_mm512_mul_pd(rn, rn), _mm512_mul_pd(rt, rt)));
    gd[0] = (d[0] + d[1]) + (d[2] + d[3]);
    gd[1] = (d[4] + d[5]) + (d[6] + d[7]);
    gr[0] = (r[0] + r[1]) + (r[2] + r[3]);
    gr[1] = (r[4] + r[5]) + (r[6] + r[7]);
  }
  _mm256_store_pd(A.rn, lo(rn));
  _mm256_store_pd(B.rn, hi(rn));
  _mm256_store_pd(A.rt, lo(rt));
  _mm256_store_pd(B.rt, hi(rt));
  const __m512d nx = both(A.nx, B.nx), ny = both(A.ny, B.ny);
  const __m512d px = _mm512_sub_pd(_mm512_mul_pd(dn, nx), _mm512_mul_pd(dt, ny));
  const __m512d py = _mm512_add_pd(_mm512_mul_pd(dn, ny), _mm512_mul_pd(dt, nx));
  const unsigned wa = A.writes, wb = B.writes;
  if ((wa | wb) & 0xf0) {
    const __m512d mj = both(A.imj, B.imj);
    const __m512d x = _mm512_add_pd(p.vjx, _mm512_mul_pd(mj, px));
    const __m512d y = _mm512_add_pd(p.vjy, _mm512_mul_pd(mj, py));
    const __m512d w = _mm512_sub_pd(p.wj, _mm512_mul_pd(both(A.iIj, B.iIj), dt));
    if (wa & 0xf0) store_rows(vb, A.oj, wa >> 4, lo(x), lo(y), lo(w));
    if (wb & 0xf0) store_rows(vb, B.oj, wb >> 4, hi(x), hi(y), hi(w));
  }
  const __m512d mi = both(A.imi, B.imi);
  const __m512d x = _mm512_sub_pd(p.vix, _mm512_mul_pd(mi, px));
  const __m512d y = _mm512_sub_pd(p.viy, _mm512_mul_pd(mi, py));
  const __m512d w = _mm512_sub_pd(p.wi, _mm512_mul_pd(both(A.iIi, B.iIi), dt));
  store_rows(vb, A.oi, wa & 0xf, lo(x), lo(y), lo(w));
  store_rows(vb, B.oi, wb & 0xf, hi(x), hi(y), hi(w));
}
}  // namespace x8

namespace x8 {
// Pairs stepped in lockstep: 1, 2, 3 gave 14.1, 13.0, 13.2 ns (as above).
constexpr int kPairs = 2;

// N pairs of one colour stepped in lockstep (their bodies are distinct, so gathering all
// before scattering any is the same as one after the other): one pair's local iterations
// are a dependency chain of about 45 cycles each, which the others' fill.
template <int N>
DEM2D_AVX512 void pairs(char* vb, LaneBlock* blk, int L, bool sums, bool frozen, double* gd,
                        double* gr) {
  Parked p[N];
  Fields F[N];
  __m512d un[N], ut[N], rn[N], rt[N];
  for (int k = 0; k < N; ++k) {
    const LaneBlock &A = blk[2 * k], &B = blk[2 * k + 1];
    gather(vb, A, B, p[k], un[k], ut[k]);
    F[k] = Fields{both(A.wn, B.wn),       both(A.wt, B.wt),   both(A.rn, B.rn),
                  both(A.rt, B.rt),       both(A.mu, B.mu),   both(A.gamma, B.gamma),
                  both(A.inv, B.inv),
                  frozen ? both(A.sfix, B.sfix) : _mm512_setzero_pd()};
    rn[k] = F[k].rn0;
    rt[k] = F[k].rt0;
  }
  for (int l = 0; l < L; ++l)
    for (int k = 0; k < N; ++k) local_step(F[k], l == 0, frozen, un[k], ut[k], rn[k], rt[k]);
  double sink[2];
  for (int k = 0; k < N; ++k)
    scatter(vb, blk[2 * k], blk[2 * k + 1], p[k], F[k], rn[k], rt[k], sums,
            sums ? gd + 2 * k : sink, sums ? gr + 2 * k : sink);
}
}  // namespace x8

// Lane blocks [begin, end) of one colour, pairs at a time; an odd block left goes to the
// AVX2 lanes. gd, gr: one sum per block of 4, as colour_avx2.
__attribute__((target("avx512f,avx512dq"))) void colour_avx512(ContactView& v, std::size_t begin,
                                                               std::size_t end, bool sums,
                                                               bool frozen, double* gd,
                                                               double* gr) {
  char* __restrict vb = reinterpret_cast<char*>(v.v.data());
  LaneBlock* __restrict blk = v.blk.data();
  const int L = v.local_iterations;
  std::size_t s = begin;
  auto sum = [&](double* g) { return sums ? g + (s - begin) / kLanes : g; };
  for (; s + 2 * x8::kPairs * kLanes <= end; s += 2 * x8::kPairs * kLanes)
    x8::pairs<x8::kPairs>(vb, blk + s / kLanes, L, sums, frozen, sum(gd), sum(gr));
  for (; s + 2 * kLanes <= end; s += 2 * kLanes)
    x8::pairs<1>(vb, blk + s / kLanes, L, sums, frozen, sum(gd), sum(gr));
  if (s < end) colour_avx2(v, s, end, sums, frozen, sum(gd), sum(gr));
}

}  // namespace dem2d

#pragma GCC diagnostic pop
