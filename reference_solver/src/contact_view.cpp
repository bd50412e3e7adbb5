#include "contact_view.hpp"

#include <algorithm>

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
  std::vector<std::uint64_t> used(static_cast<std::size_t>(kMaxColours) * words, 0);
  std::vector<std::int8_t> colour(nc, -1);
  std::vector<std::size_t> count(kMaxColours, 0);
  std::size_t overflow = 0;
  for (std::size_t a = 0; a < nc; ++a) {
    const Body& bi_ = b[c[a].i];
    const Body& bj_ = b[c[a].j];
    if (!isotropic(bi_) || !isotropic(bj_)) {
      ++overflow;
      continue;
    }
    const bool di = dynamic(bi_), dj = dynamic(bj_);
    for (int k = 0; k < kMaxColours; ++k) {
      std::uint64_t* u = used.data() + static_cast<std::size_t>(k) * words;
      const std::size_t i = c[a].i, j = c[a].j;
      if ((di && (u[i >> 6] >> (i & 63) & 1)) || (dj && (u[j >> 6] >> (j & 63) & 1))) continue;
      if (di) u[i >> 6] |= std::uint64_t(1) << (i & 63);
      if (dj) u[j >> 6] |= std::uint64_t(1) << (j & 63);
      colour[a] = static_cast<std::int8_t>(k);
      ++count[k];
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
  const std::int32_t dummy = static_cast<std::int32_t>(nb);
  auto size = [&](auto& v, auto fill) { v.assign(slots, fill); };
  size(bi, dummy); size(bj, dummy); size(table, -1);
  for (auto* v : {&nx, &ny, &ri, &rj, &gamma, &shift, &shift_t, &gshift, &mu, &wn, &wt, &imi, &iIi,
                  &imj, &iIj, &rn, &rt, &qn, &qt})
    size(*v, 0.0);
  std::vector<std::size_t> next(colour_begin.begin(), colour_begin.end() - 1);
  std::size_t next_over = overflow_begin;
  for (std::size_t a = 0; a < nc; ++a) {
    const std::size_t s = colour[a] >= 0 ? next[colour[a]]++ : next_over++;
    const Contact& k = c[a];
    const Body& J = b[k.j];
    bi[s] = k.i;
    table[s] = static_cast<std::int32_t>(a);
    nx[s] = k.nx; ny[s] = k.ny; ri[s] = k.ri; rj[s] = k.rj;
    gamma[s] = k.gamma; shift[s] = k.shift; gshift[s] = k.shift; mu[s] = k.mu;
    if (dynamic(J)) {
      bj[s] = k.j;
    } else {  // a fixed wall: its (constant) velocity into the shifts, j the dummy
      bj[s] = dummy;
      shift[s] = k.shift + (J.vx * k.nx + J.vy * k.ny);
      shift_t[s] = (-J.vx * k.ny + J.vy * k.nx) - k.rj * J.w;
    }
    wn[s] = w_n ? w_n[a] : 0.0;
    wt[s] = w_t ? w_t[a] : 0.0;
    imi[s] = b[k.i].imx; iIi[s] = b[k.i].iI; imj[s] = J.imx; iIj[s] = J.iI;
    rn[s] = k.rn; rt[s] = k.rt;
    qn[s] = q_n ? q_n[a] : 0.0;
    qt[s] = q_t ? q_t[a] : 0.0;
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
    if (table[s] < 0) continue;
    c[table[s]].rn = rn[s];
    c[table[s]].rt = rt[s];
  }
  for (std::size_t k = 0; k < bodies; ++k) {
    if (!dynamic(b[k])) continue;
    b[k].vx = v[k].vx;
    b[k].vy = v[k].vy;
    b[k].w = v[k].w;
  }
}

}  // namespace dem2d
