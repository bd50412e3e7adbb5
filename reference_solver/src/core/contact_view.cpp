#include "contact_view.hpp"

#include <algorithm>
#include <cstring>

namespace dem2d {

namespace {
bool dynamic(const Body& b) { return b.imx > 0 || b.imy > 0 || b.iI > 0; }
bool isotropic(const Body& b) { return b.imx == b.imy; }
}  // namespace

void ContactView::build(const std::vector<Contact>& c, const Body* b, std::size_t nb,
                        const double* q_n, const double* q_t, const double* w_n,
                        const double* w_t, int local_its) {
  local_iterations = (w_n && w_t) ? std::max(1, local_its) : 1;
  bodies = nb;
  const std::size_t nc = c.size();
  // Greedy colouring in table order (by grain id, i.e. through space): the first colour
  // where neither dynamic body is taken. One bit per body and colour.
  const std::size_t words = (nb + 63) / 64;
  static thread_local std::vector<std::uint64_t> used;
  used.assign(static_cast<std::size_t>(kMaxColours) * words, 0);
  std::vector<std::int8_t> colour(nc, -1);
  std::vector<std::size_t> count(kMaxColours, 0), pairs(kMaxColours, 0);
  std::size_t overflow = 0;
  for (std::size_t a = 0; a < nc; ++a) {
    const Body& bi_ = b[c[a].i];
    const Body& bj_ = b[c[a].j];
    if (!isotropic(bi_) || !isotropic(bj_)) {
      ++overflow;
      continue;
    }
    const bool di = dynamic(bi_), dj = dynamic(bj_);
    const std::size_t i = c[a].i, j = c[a].j;
    for (int k = 0; k < kMaxColours; ++k) {
      std::uint64_t* u = used.data() + static_cast<std::size_t>(k) * words;
      if ((di && (u[i >> 6] >> (i & 63) & 1)) || (dj && (u[j >> 6] >> (j & 63) & 1))) continue;
      if (di) u[i >> 6] |= std::uint64_t(1) << (i & 63);
      if (dj) u[j >> 6] |= std::uint64_t(1) << (j & 63);
      colour[a] = static_cast<std::int8_t>(k);
      ++count[k];
      if (dj) ++pairs[k];
      break;
    }
    if (colour[a] < 0) ++overflow;
  }
  int ncol = 0;
  for (int k = 0; k < kMaxColours; ++k)
    if (count[k]) ncol = k + 1;
  colour_begin.assign(ncol + 1, 0);
  for (int k = 0; k < ncol; ++k)
    colour_begin[k + 1] = colour_begin[k] + (count[k] + kLanes - 1) / kLanes * kLanes;
  overflow_begin = colour_begin[ncol];
  slots = overflow_begin + overflow;
  const std::size_t nblk = (slots + kLanes - 1) / kLanes;
  const std::int32_t dummy = static_cast<std::int32_t>(nb);
  LaneBlock inert;
  std::memset(&inert, 0, sizeof inert);
  ColdBlock inert_cold;
  std::memset(&inert_cold, 0, sizeof inert_cold);
  for (int l = 0; l < kLanes; ++l) {
    inert_cold.bi[l] = inert_cold.bj[l] = dummy;
    inert_cold.table[l] = -1;
  }
  blk.assign(nblk, inert);
  cold.assign(nblk, inert_cold);
  // Within each colour: contacts whose j is dynamic (grain pairs) first, then those on a
  // fixed wall, each in table order.
  std::vector<std::size_t> next(colour_begin.begin(), colour_begin.end() - 1), walls_at(ncol);
  for (int k = 0; k < ncol; ++k) walls_at[k] = colour_begin[k] + pairs[k];
  std::size_t next_over = overflow_begin;
  for (std::size_t a = 0; a < nc; ++a) {
    const int col = colour[a];
    const Contact& k = c[a];
    const Body& J = b[k.j];
    const bool dj = dynamic(J);
    const std::size_t s = col < 0 ? next_over++ : (dj ? next[col]++ : walls_at[col]++);
    LaneBlock& B = blk[s / kLanes];
    ColdBlock& C = cold[s / kLanes];
    const int l = static_cast<int>(s % kLanes);
    C.bi[l] = k.i;
    C.table[l] = static_cast<std::int32_t>(a);
    B.nx[l] = k.nx; B.ny[l] = k.ny; B.ri[l] = k.ri; B.rj[l] = k.rj;
    B.gamma[l] = k.gamma; B.shift[l] = k.shift; C.gshift[l] = k.shift; B.mu[l] = k.mu;
    if (dj) {
      C.bj[l] = k.j;
    } else {  // a fixed wall: its (constant) velocity into the shifts, j the dummy
      C.bj[l] = dummy;
      B.shift[l] = k.shift + (J.vx * k.nx + J.vy * k.ny);
      B.shift_t[l] = (-J.vx * k.ny + J.vy * k.nx) - k.rj * J.w;
    }
    B.wn[l] = w_n ? w_n[a] : 0.0;
    B.wt[l] = w_t ? w_t[a] : 0.0;
    B.imi[l] = b[k.i].imx; B.iIi[l] = b[k.i].iI * k.ri; B.imj[l] = J.imx; B.iIj[l] = J.iI * k.rj;
    B.inv[l] = 1.0 / (1.0 + k.mu * k.mu);
    B.rn[l] = k.rn; B.rt[l] = k.rt;
    C.qn[l] = q_n ? q_n[a] : 0.0;
    C.qt[l] = q_t ? q_t[a] : 0.0;
  }
  for (std::size_t g = 0; g < nblk; ++g) {
    LaneBlock& B = blk[g];
    const ColdBlock& C = cold[g];
    B.writes = 0;
    for (int l = 0; l < kLanes; ++l) {
      B.oi[l] = C.bi[l] * static_cast<std::int32_t>(sizeof(BodyVel));
      B.oj[l] = C.bj[l] * static_cast<std::int32_t>(sizeof(BodyVel));
      if (C.bi[l] != dummy) B.writes |= 1u << l;
      if (C.bj[l] != dummy) B.writes |= 1u << (4 + l);
    }
  }
  v.resize(nb + 1);
  bimx.resize(nb + 1);
  bimy.resize(nb + 1);
  biI.resize(nb + 1);
  for (std::size_t k = 0; k < nb; ++k) {
    v[k] = BodyVel{b[k].vx, b[k].vy, b[k].w, 0.0};
    bimx[k] = b[k].imx;
    bimy[k] = b[k].imy;
    biI[k] = b[k].iI;
  }
  v[nb] = BodyVel{0, 0, 0, 0};
  bimx[nb] = bimy[nb] = biI[nb] = 0;
}

void ContactView::write_back(std::vector<Contact>& c, Body* b) const {
  for (std::size_t s = 0; s < slots; ++s) {
    const std::int32_t a = table(s);
    if (a < 0) continue;
    c[a].rn = rn(s);
    c[a].rt = rt(s);
  }
  for (std::size_t k = 0; k < bodies; ++k) {
    if (!dynamic(b[k])) continue;
    b[k].vx = v[k].vx;
    b[k].vy = v[k].vy;
    b[k].w = v[k].w;
  }
}

}  // namespace dem2d
