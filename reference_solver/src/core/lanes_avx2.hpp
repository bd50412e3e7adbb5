// Body rows in AVX2 registers: 4 records (vx, vy, w, pad) of contact_view.hpp's BodyVel
// transposed into lanes and back, as Box2D v3's contact_solver.c does with its body states.
// For the files that enable AVX2 per function (target attribute): no FMA, the portable
// baseline's rounding.
#pragma once
#include <immintrin.h>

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

}  // namespace dem2d
