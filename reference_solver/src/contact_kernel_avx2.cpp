// The lanes of contact_kernel.cpp, 4 contacts at a time in AVX2 registers of doubles.
// Same operations in the same order as `lane()` (no FMA: the build keeps the portable
// baseline and this function enables AVX2 only), so the results are bit-identical.
// Bodies are gathered as 4 rows (vx, vy, w, pad) and transposed, as Box2D v3's
// contact_solver.c does with its body states.
#include <immintrin.h>

#include "contact_kernel.hpp"

namespace dem2d {

namespace {
__attribute__((target("avx2"))) inline void transpose(__m256d r0, __m256d r1, __m256d r2,
                                                      __m256d r3, __m256d& vx, __m256d& vy,
                                                      __m256d& w) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  vx = _mm256_permute2f128_pd(t0, t2, 0x20);
  w = _mm256_permute2f128_pd(t0, t2, 0x31);
  vy = _mm256_permute2f128_pd(t1, t3, 0x20);
}

__attribute__((target("avx2"))) inline void untranspose(__m256d vx, __m256d vy, __m256d w,
                                                        __m256d& r0, __m256d& r1, __m256d& r2,
                                                        __m256d& r3) {
  const __m256d z = _mm256_setzero_pd();
  const __m256d t0 = _mm256_permute2f128_pd(vx, w, 0x20), t2 = _mm256_permute2f128_pd(vx, w, 0x31);
  const __m256d t1 = _mm256_permute2f128_pd(vy, z, 0x20), t3 = _mm256_permute2f128_pd(vy, z, 0x31);
  r0 = _mm256_unpacklo_pd(t0, t1);
  r1 = _mm256_unpackhi_pd(t0, t1);
  r2 = _mm256_unpacklo_pd(t2, t3);
  r3 = _mm256_unpackhi_pd(t2, t3);
}
}  // namespace

namespace {
// One group of 4 slots in flight. The kernel keeps two groups in flight and steps them
// in lockstep: a group's local iterations are one long dependency chain, and two
// independent chains keep the processor's units busy.
struct Group {
  std::size_t s;
  __m256d vix, viy, wi, vjx, vjy, wj, nx, ny, ri, rj, un, ut, mu, g, wn, wt, rn0, rt0, inv, rn, rt;
};

__attribute__((target("avx2"))) inline void load(ContactView& v, const double* vb, Group& q) {
  const std::size_t s = q.s;
  const std::int32_t* bi = v.bi.data() + s;
  const std::int32_t* bj = v.bj.data() + s;
  transpose(_mm256_loadu_pd(vb + 4 * bi[0]), _mm256_loadu_pd(vb + 4 * bi[1]),
            _mm256_loadu_pd(vb + 4 * bi[2]), _mm256_loadu_pd(vb + 4 * bi[3]), q.vix, q.viy, q.wi);
  transpose(_mm256_loadu_pd(vb + 4 * bj[0]), _mm256_loadu_pd(vb + 4 * bj[1]),
            _mm256_loadu_pd(vb + 4 * bj[2]), _mm256_loadu_pd(vb + 4 * bj[3]), q.vjx, q.vjy, q.wj);
  const __m256d sign = _mm256_set1_pd(-0.0);
  q.nx = _mm256_loadu_pd(&v.nx[s]);
  q.ny = _mm256_loadu_pd(&v.ny[s]);
  const __m256d tx = _mm256_xor_pd(q.ny, sign), ty = q.nx;
  q.ri = _mm256_loadu_pd(&v.ri[s]);
  q.rj = _mm256_loadu_pd(&v.rj[s]);
  const __m256d dvx = _mm256_sub_pd(q.vjx, q.vix), dvy = _mm256_sub_pd(q.vjy, q.viy);
  q.un = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dvx, q.nx), _mm256_mul_pd(dvy, q.ny)),
                       _mm256_loadu_pd(&v.shift[s]));
  q.ut = _mm256_add_pd(
      _mm256_sub_pd(_mm256_sub_pd(_mm256_add_pd(_mm256_mul_pd(dvx, tx), _mm256_mul_pd(dvy, ty)),
                                  _mm256_mul_pd(q.rj, q.wj)),
                    _mm256_mul_pd(q.ri, q.wi)),
      _mm256_loadu_pd(&v.shift_t[s]));
  q.mu = _mm256_loadu_pd(&v.mu[s]);
  q.g = _mm256_loadu_pd(&v.gamma[s]);
  q.wn = _mm256_loadu_pd(&v.wn[s]);
  q.wt = _mm256_loadu_pd(&v.wt[s]);
  q.rn0 = q.rn = _mm256_loadu_pd(&v.rn[s]);
  q.rt0 = q.rt = _mm256_loadu_pd(&v.rt[s]);
  q.inv = _mm256_div_pd(_mm256_set1_pd(1.0),
                        _mm256_add_pd(_mm256_set1_pd(1.0), _mm256_mul_pd(q.mu, q.mu)));
}

__attribute__((target("avx2"))) inline void local_step(Group& q, bool first) {
  const __m256d sign = _mm256_set1_pd(-0.0), zero = _mm256_setzero_pd();
  const __m256d uhn = first ? q.un : _mm256_add_pd(q.un, _mm256_mul_pd(q.wn, _mm256_sub_pd(q.rn, q.rn0)));
  const __m256d uht = first ? q.ut : _mm256_add_pd(q.ut, _mm256_mul_pd(q.wt, _mm256_sub_pd(q.rt, q.rt0)));
  const __m256d tn = _mm256_sub_pd(
      q.rn, _mm256_mul_pd(q.g, _mm256_add_pd(uhn, _mm256_mul_pd(q.mu, _mm256_andnot_pd(sign, uht)))));
  const __m256d tt = _mm256_sub_pd(q.rt, _mm256_mul_pd(q.g, uht));
  const __m256d at = _mm256_andnot_pd(sign, tt);
  const __m256d rns = _mm256_mul_pd(_mm256_add_pd(tn, _mm256_mul_pd(q.mu, at)), q.inv);
  const __m256d rts = _mm256_or_pd(_mm256_andnot_pd(sign, _mm256_mul_pd(q.mu, rns)),
                                   _mm256_and_pd(sign, tt));
  const __m256d sep = _mm256_cmp_pd(_mm256_mul_pd(q.mu, at), _mm256_xor_pd(tn, sign), _CMP_LE_OQ);
  const __m256d stick = _mm256_cmp_pd(at, _mm256_mul_pd(q.mu, tn), _CMP_LE_OQ);
  q.rn = _mm256_blendv_pd(_mm256_blendv_pd(rns, tn, stick), zero, sep);
  q.rt = _mm256_blendv_pd(_mm256_blendv_pd(rts, tt, stick), zero, sep);
}

__attribute__((target("avx2"))) inline void store(ContactView& v, double* vb, Group& q,
                                                  bool sums, double* gd, double* gr) {
  const std::size_t s = q.s;
  const std::int32_t dummy = static_cast<std::int32_t>(v.bodies);
  const std::int32_t* bi = v.bi.data() + s;
  const std::int32_t* bj = v.bj.data() + s;
  const __m256d dn = _mm256_sub_pd(q.rn, q.rn0), dt = _mm256_sub_pd(q.rt, q.rt0);
  if (sums) {
    alignas(32) double d[4], r[4];
    _mm256_store_pd(d, _mm256_add_pd(_mm256_mul_pd(dn, dn), _mm256_mul_pd(dt, dt)));
    _mm256_store_pd(r, _mm256_add_pd(_mm256_mul_pd(q.rn, q.rn), _mm256_mul_pd(q.rt, q.rt)));
    *gd = (d[0] + d[1]) + (d[2] + d[3]);
    *gr = (r[0] + r[1]) + (r[2] + r[3]);
  }
  const __m256d px = _mm256_sub_pd(_mm256_mul_pd(dn, q.nx), _mm256_mul_pd(dt, q.ny));
  const __m256d py = _mm256_add_pd(_mm256_mul_pd(dn, q.ny), _mm256_mul_pd(dt, q.nx));
  const __m256d mi = _mm256_loadu_pd(&v.imi[s]), mj = _mm256_loadu_pd(&v.imj[s]);
  const __m256d vjx = _mm256_add_pd(q.vjx, _mm256_mul_pd(mj, px));
  const __m256d vjy = _mm256_add_pd(q.vjy, _mm256_mul_pd(mj, py));
  const __m256d wj = _mm256_sub_pd(q.wj, _mm256_mul_pd(_mm256_mul_pd(_mm256_loadu_pd(&v.iIj[s]), q.rj), dt));
  const __m256d vix = _mm256_sub_pd(q.vix, _mm256_mul_pd(mi, px));
  const __m256d viy = _mm256_sub_pd(q.viy, _mm256_mul_pd(mi, py));
  const __m256d wi = _mm256_sub_pd(q.wi, _mm256_mul_pd(_mm256_mul_pd(_mm256_loadu_pd(&v.iIi[s]), q.ri), dt));
  __m256d r0, r1, r2, r3;
  untranspose(vjx, vjy, wj, r0, r1, r2, r3);
  if (bj[0] != dummy) _mm256_storeu_pd(vb + 4 * bj[0], r0);
  if (bj[1] != dummy) _mm256_storeu_pd(vb + 4 * bj[1], r1);
  if (bj[2] != dummy) _mm256_storeu_pd(vb + 4 * bj[2], r2);
  if (bj[3] != dummy) _mm256_storeu_pd(vb + 4 * bj[3], r3);
  untranspose(vix, viy, wi, r0, r1, r2, r3);
  if (bi[0] != dummy) _mm256_storeu_pd(vb + 4 * bi[0], r0);
  if (bi[1] != dummy) _mm256_storeu_pd(vb + 4 * bi[1], r1);
  if (bi[2] != dummy) _mm256_storeu_pd(vb + 4 * bi[2], r2);
  if (bi[3] != dummy) _mm256_storeu_pd(vb + 4 * bi[3], r3);
  _mm256_storeu_pd(&v.rn[s], q.rn);
  _mm256_storeu_pd(&v.rt[s], q.rt);
}
}  // namespace

__attribute__((target("avx2"))) void colour_avx2(ContactView& v, std::size_t begin,
                                                 std::size_t end, bool sums, double* gd,
                                                 double* gr) {
  double* vb = reinterpret_cast<double*>(v.v.data());
  const int L = v.local_iterations;
  double dummy_sum[2];
  std::size_t s = begin;
  for (; s + 2 * kLanes <= end; s += 2 * kLanes) {
    Group a, b;
    a.s = s;
    b.s = s + kLanes;
    load(v, vb, a);
    load(v, vb, b);
    for (int l = 0; l < L; ++l) {
      local_step(a, l == 0);
      local_step(b, l == 0);
    }
    const std::size_t k = (s - begin) / kLanes;
    store(v, vb, a, sums, sums ? gd + k : dummy_sum, sums ? gr + k : dummy_sum + 1);
    store(v, vb, b, sums, sums ? gd + k + 1 : dummy_sum, sums ? gr + k + 1 : dummy_sum + 1);
  }
  if (s < end) {
    Group a;
    a.s = s;
    load(v, vb, a);
    for (int l = 0; l < L; ++l) local_step(a, l == 0);
    const std::size_t k = (s - begin) / kLanes;
    store(v, vb, a, sums, sums ? gd + k : dummy_sum, sums ? gr + k : dummy_sum + 1);
  }
}

}  // namespace dem2d
