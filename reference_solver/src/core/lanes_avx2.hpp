// Body rows in AVX2 registers: 4 records (vx, vy, w, pad) of contact_view.hpp's BodyVel
// transposed into lanes and back, as Box2D v3's contact_solver.c does with its body states;
// a 4-slot sum added in slot order; the cone projection.
// For the files that enable AVX2 per function (target attribute): no FMA, the portable
// baseline's rounding.
#pragma once
#include <immintrin.h>

#include <cstdint>

namespace dem2d {
__attribute__((target("avx2"), always_inline)) inline void transpose(__m256d r0, __m256d r1, __m256d r2,
                                                      __m256d r3, __m256d& vx, __m256d& vy,
                                                      __m256d& w) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  vx = _mm256_permute2f128_pd(t0, t2, 0x20);
  w = _mm256_permute2f128_pd(t0, t2, 0x31);
  vy = _mm256_permute2f128_pd(t1, t3, 0x20);
}

__attribute__((target("avx2"), always_inline)) inline void untranspose(__m256d vx, __m256d vy, __m256d w,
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

// The 4 body records at byte offsets o of vb, transposed into lanes.
__attribute__((target("avx2"), always_inline)) inline void load_rows(const char* vb,
                                                                     const std::int32_t* o,
                                                                     __m256d& vx, __m256d& vy,
                                                                     __m256d& w) {
  auto P = [vb](std::int32_t off) { return reinterpret_cast<const double*>(vb + off); };
  transpose(_mm256_loadu_pd(P(o[0])), _mm256_loadu_pd(P(o[1])), _mm256_loadu_pd(P(o[2])),
            _mm256_loadu_pd(P(o[3])), vx, vy, w);
}

// The lanes back into the records at o, those whose bit is set in `bits` (4 bits).
__attribute__((target("avx2"), always_inline)) inline void store_rows(char* vb,
                                                                      const std::int32_t* o,
                                                                      unsigned bits, __m256d vx,
                                                                      __m256d vy, __m256d w) {
  auto P = [vb](std::int32_t off) { return reinterpret_cast<double*>(vb + off); };
  __m256d r0, r1, r2, r3;
  untranspose(vx, vy, w, r0, r1, r2, r3);
  if (bits & 1) _mm256_storeu_pd(P(o[0]), r0);
  if (bits & 2) _mm256_storeu_pd(P(o[1]), r1);
  if (bits & 4) _mm256_storeu_pd(P(o[2]), r2);
  if (bits & 8) _mm256_storeu_pd(P(o[3]), r3);
}

// acc += t[0], += t[1], += t[2], += t[3]: a sum over 4 slots in the scalar loop's order.
__attribute__((target("avx2"), always_inline)) inline void add_in_slot_order(double& acc, __m256d t) {
  alignas(32) double x[4];
  _mm256_store_pd(x, t);
  acc += x[0];
  acc += x[1];
  acc += x[2];
  acc += x[3];
}

// bipotential.hpp project_cone on 4 lanes, the same operations: separation (0, 0), stick
// (tn, tt), or onto the boundary ((tn + mu |tt|) / (1 + mu^2), its mu-multiple signed as tt).
__attribute__((target("avx2"), always_inline)) inline void project_cone_avx2(
    __m256d tn, __m256d tt, __m256d mu, __m256d& pn, __m256d& pt) {
  const __m256d sign = _mm256_set1_pd(-0.0), zero = _mm256_setzero_pd();
  const __m256d at = _mm256_andnot_pd(sign, tt);
  const __m256d sep = _mm256_cmp_pd(_mm256_mul_pd(mu, at), _mm256_xor_pd(tn, sign), _CMP_LE_OQ);
  const __m256d stick = _mm256_cmp_pd(at, _mm256_mul_pd(mu, tn), _CMP_LE_OQ);
  const __m256d rns = _mm256_div_pd(_mm256_add_pd(tn, _mm256_mul_pd(mu, at)),
                                    _mm256_add_pd(_mm256_set1_pd(1.0), _mm256_mul_pd(mu, mu)));
  const __m256d rts = _mm256_or_pd(_mm256_andnot_pd(sign, _mm256_mul_pd(mu, rns)),
                                   _mm256_and_pd(sign, tt));
  pn = _mm256_blendv_pd(_mm256_blendv_pd(rns, tn, stick), zero, sep);
  pt = _mm256_blendv_pd(_mm256_blendv_pd(rts, tt, stick), zero, sep);
}

}  // namespace dem2d
