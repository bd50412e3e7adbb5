// The lanes of contact_kernel.cpp, 4 contacts at a time in AVX2 registers of doubles.
// Same operations in the same order as `lane()` (no FMA: the build keeps the portable
// baseline and this function enables AVX2 only), so the results are bit-identical.
// Bodies are gathered as 4 rows (vx, vy, w, pad) and transposed (lanes_avx2.hpp).
#include <immintrin.h>

#include "contact_kernel.hpp"
#include "lanes_avx2.hpp"

namespace dem2d {


// A group's local iterations are one long dependency chain (about 40 cycles a step):
// two groups are stepped in lockstep so that their chains overlap, which the processor
// cannot do by itself (a group is about 250 instructions, its reorder window's size).
// The bodies' velocities wait on the stack during the iterations, so that the live
// values fit in the 16 ymm registers; a block's fields are read where they are used.
namespace {
struct alignas(32) Parked {
  __m256d vix, viy, wi, vjx, vjy, wj;
};

__attribute__((target("avx2"), always_inline)) inline void gather(
    const char* __restrict vb, const LaneBlock& B, Parked& p, __m256d& un, __m256d& ut) {
  const __m256d sign = _mm256_set1_pd(-0.0);
  __m256d vix, viy, wi, vjx, vjy, wj;
  load_rows(vb, B.oi, vix, viy, wi);
  load_rows(vb, B.oj, vjx, vjy, wj);
  const __m256d nx = _mm256_load_pd(B.nx), ny = _mm256_load_pd(B.ny);
  const __m256d dvx = _mm256_sub_pd(vjx, vix), dvy = _mm256_sub_pd(vjy, viy);
  const __m256d tx = _mm256_xor_pd(ny, sign);
  un = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dvx, nx), _mm256_mul_pd(dvy, ny)),
                     _mm256_load_pd(B.shift));
  ut = _mm256_add_pd(
      _mm256_sub_pd(_mm256_sub_pd(_mm256_add_pd(_mm256_mul_pd(dvx, tx), _mm256_mul_pd(dvy, nx)),
                                  _mm256_mul_pd(_mm256_load_pd(B.rj), wj)),
                    _mm256_mul_pd(_mm256_load_pd(B.ri), wi)),
      _mm256_load_pd(B.shift_t));
  p = Parked{vix, viy, wi, vjx, vjy, wj};
}

// One predictor-corrector step of the bipotential on the 4 lanes (bipotential.hpp).
__attribute__((target("avx2"), always_inline)) inline void local_step(
    const LaneBlock& B, bool first, bool frozen, __m256d un, __m256d ut, __m256d& rn,
    __m256d& rt) {
  const __m256d sign = _mm256_set1_pd(-0.0), zero = _mm256_setzero_pd();
  __m256d uhn = un, uht = ut;
  if (!first) {
    uhn = _mm256_add_pd(un, _mm256_mul_pd(_mm256_load_pd(B.wn), _mm256_sub_pd(rn, _mm256_load_pd(B.rn))));
    uht = _mm256_add_pd(ut, _mm256_mul_pd(_mm256_load_pd(B.wt), _mm256_sub_pd(rt, _mm256_load_pd(B.rt))));
  }
  const __m256d mu = _mm256_load_pd(B.mu), g = _mm256_load_pd(B.gamma);
  const __m256d s = frozen ? _mm256_load_pd(B.sfix) : _mm256_mul_pd(mu, _mm256_andnot_pd(sign, uht));
  const __m256d tn = _mm256_sub_pd(rn, _mm256_mul_pd(g, _mm256_add_pd(uhn, s)));
  const __m256d tt = _mm256_sub_pd(rt, _mm256_mul_pd(g, uht));
  const __m256d at = _mm256_andnot_pd(sign, tt);
  const __m256d rns = _mm256_mul_pd(_mm256_add_pd(tn, _mm256_mul_pd(mu, at)), _mm256_load_pd(B.inv));
  const __m256d rts = _mm256_or_pd(_mm256_andnot_pd(sign, _mm256_mul_pd(mu, rns)),
                                   _mm256_and_pd(sign, tt));
  const __m256d sep = _mm256_cmp_pd(_mm256_mul_pd(mu, at), _mm256_xor_pd(tn, sign), _CMP_LE_OQ);
  const __m256d stick = _mm256_cmp_pd(at, _mm256_mul_pd(mu, tn), _CMP_LE_OQ);
  rn = _mm256_blendv_pd(_mm256_blendv_pd(rns, tn, stick), zero, sep);
  rt = _mm256_blendv_pd(_mm256_blendv_pd(rts, tt, stick), zero, sep);
}

__attribute__((target("avx2"), always_inline)) inline void scatter(
    char* __restrict vb, LaneBlock& B, const Parked& p, __m256d rn, __m256d rt, bool sums,
    double* gd, double* gr) {
  const __m256d dn = _mm256_sub_pd(rn, _mm256_load_pd(B.rn));
  const __m256d dt = _mm256_sub_pd(rt, _mm256_load_pd(B.rt));
  if (sums) {
    alignas(32) double d[4], r[4];
    _mm256_store_pd(d, _mm256_add_pd(_mm256_mul_pd(dn, dn), _mm256_mul_pd(dt, dt)));
    _mm256_store_pd(r, _mm256_add_pd(_mm256_mul_pd(rn, rn), _mm256_mul_pd(rt, rt)));
    *gd = (d[0] + d[1]) + (d[2] + d[3]);
    *gr = (r[0] + r[1]) + (r[2] + r[3]);
  }
  _mm256_store_pd(B.rn, rn);
  _mm256_store_pd(B.rt, rt);
  const __m256d nx = _mm256_load_pd(B.nx), ny = _mm256_load_pd(B.ny);
  const __m256d px = _mm256_sub_pd(_mm256_mul_pd(dn, nx), _mm256_mul_pd(dt, ny));
  const __m256d py = _mm256_add_pd(_mm256_mul_pd(dn, ny), _mm256_mul_pd(dt, nx));
  const unsigned w = B.writes;
  if (w & 0xf0) {
    const __m256d mj = _mm256_load_pd(B.imj);
    store_rows(vb, B.oj, w >> 4, _mm256_add_pd(p.vjx, _mm256_mul_pd(mj, px)),
               _mm256_add_pd(p.vjy, _mm256_mul_pd(mj, py)),
               _mm256_sub_pd(p.wj, _mm256_mul_pd(_mm256_load_pd(B.iIj), dt)));
  }
  const __m256d mi = _mm256_load_pd(B.imi);
  store_rows(vb, B.oi, w & 0xf, _mm256_sub_pd(p.vix, _mm256_mul_pd(mi, px)),
             _mm256_sub_pd(p.viy, _mm256_mul_pd(mi, py)),
             _mm256_sub_pd(p.wi, _mm256_mul_pd(_mm256_load_pd(B.iIi), dt)));
}
}  // namespace

__attribute__((target("avx2"))) void colour_avx2(ContactView& v, std::size_t begin,
                                                 std::size_t end, bool sums, bool frozen,
                                                 double* gd, double* gr) {
  char* __restrict vb = reinterpret_cast<char*>(v.v.data());
  LaneBlock* __restrict blk = v.blk.data();
  const int L = v.local_iterations;
  double sink[2];
  std::size_t s = begin;
  // Two groups at a time: their bodies are distinct (one colour), so gathering both
  // before scattering either is the same as one after the other.
  for (; s + 2 * kLanes <= end; s += 2 * kLanes) {
    LaneBlock& A = blk[s / kLanes];
    LaneBlock& B = blk[s / kLanes + 1];
    Parked pa, pb;
    __m256d una, uta, unb, utb;
    gather(vb, A, pa, una, uta);
    gather(vb, B, pb, unb, utb);
    __m256d rna = _mm256_load_pd(A.rn), rta = _mm256_load_pd(A.rt);
    __m256d rnb = _mm256_load_pd(B.rn), rtb = _mm256_load_pd(B.rt);
    for (int l = 0; l < L; ++l) {
      local_step(A, l == 0, frozen, una, uta, rna, rta);
      local_step(B, l == 0, frozen, unb, utb, rnb, rtb);
    }
    const std::size_t k = (s - begin) / kLanes;
    scatter(vb, A, pa, rna, rta, sums, sums ? gd + k : sink, sums ? gr + k : sink + 1);
    scatter(vb, B, pb, rnb, rtb, sums, sums ? gd + k + 1 : sink, sums ? gr + k + 1 : sink + 1);
  }
  if (s < end) {
    LaneBlock& A = blk[s / kLanes];
    Parked pa;
    __m256d una, uta;
    gather(vb, A, pa, una, uta);
    __m256d rna = _mm256_load_pd(A.rn), rta = _mm256_load_pd(A.rt);
    for (int l = 0; l < L; ++l) local_step(A, l == 0, frozen, una, uta, rna, rta);
    const std::size_t k = (s - begin) / kLanes;
    scatter(vb, A, pa, rna, rta, sums, sums ? gd + k : sink, sums ? gr + k : sink + 1);
  }
}

// view_residual's sums (contact_kernel.cpp) on every lane block: u from the bodies as
// gather() forms it, the natural map's projection as project_cone, each term added slot by
// slot in slot order; padding lanes add +0 (the sums are of squares: never -0).
__attribute__((target("avx2"))) void view_residual_sums_avx2(const ContactView& v, double rho,
                                                             double& se, double& sc,
                                                             double& su, double& sr) {
  const char* vb = reinterpret_cast<const char*>(v.v.data());
  const __m256d sign = _mm256_set1_pd(-0.0), zero = _mm256_setzero_pd();
  const __m256d R = _mm256_set1_pd(rho);
  double a_se = se, a_sc = sc, a_su = su, a_sr = sr;
  const std::size_t nblk = (v.slots + kLanes - 1) / kLanes;
  for (std::size_t g = 0; g < nblk; ++g) {
    const LaneBlock& B = v.blk[g];
    const ColdBlock& C = v.cold[g];
    const __m256d live = _mm256_castsi256_pd(_mm256_cmpgt_epi64(
        _mm256_cvtepi32_epi64(_mm_loadu_si128(reinterpret_cast<const __m128i*>(C.table))),
        _mm256_set1_epi64x(-1)));
    Parked parked;  // the velocities gather() keeps for a scatter: unused here
    __m256d un, ut;
    gather(vb, B, parked, un, ut);
    const __m256d rn = _mm256_load_pd(B.rn), rt = _mm256_load_pd(B.rt), mu = _mm256_load_pd(B.mu);
    const __m256d tn = _mm256_sub_pd(
        rn, _mm256_mul_pd(R, _mm256_add_pd(un, _mm256_mul_pd(mu, _mm256_andnot_pd(sign, ut)))));
    const __m256d tt = _mm256_sub_pd(rt, _mm256_mul_pd(R, ut));
    __m256d pn, pt;
    project_cone_avx2(tn, tt, mu, pn, pt);
    const __m256d en = _mm256_div_pd(_mm256_sub_pd(rn, pn), R), et = _mm256_div_pd(_mm256_sub_pd(rt, pt), R);
    add_in_slot_order(a_se, _mm256_and_pd(live, _mm256_add_pd(_mm256_mul_pd(en, en), _mm256_mul_pd(et, et))));
    const __m256d closing = _mm256_and_pd(live, _mm256_cmp_pd(un, zero, _CMP_LT_OQ));
    add_in_slot_order(a_sc, _mm256_and_pd(closing, _mm256_mul_pd(un, un)));
    const __m256d up = _mm256_sub_pd(un, _mm256_load_pd(C.gshift));
    add_in_slot_order(a_su, _mm256_and_pd(live, _mm256_add_pd(_mm256_mul_pd(up, up), _mm256_mul_pd(ut, ut))));
    const __m256d wn = _mm256_sub_pd(un, _mm256_load_pd(C.qn)), wt = _mm256_sub_pd(ut, _mm256_load_pd(C.qt));
    add_in_slot_order(a_sr, _mm256_and_pd(live, _mm256_add_pd(_mm256_mul_pd(wn, wn), _mm256_mul_pd(wt, wt))));
  }
  se = a_se;
  sc = a_sc;
  su = a_su;
  sr = a_sr;
}

}  // namespace dem2d
