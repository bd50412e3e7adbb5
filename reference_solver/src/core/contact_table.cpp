#include "contact_table.hpp"

#include <algorithm>
#include <cmath>

namespace dem2d {

void ContactTable::clear() {
  c.clear(); key.clear(); gap.clear(); px.clear(); py.clear(); qn.clear(); qt.clear();
  wn.clear(); wt.clear();
}

namespace {
constexpr std::uint64_t kWallKey = 0xfffffff0u;

void push(ContactTable& t, std::uint64_t key, int i, int j, double nx, double ny, double ri,
          double rj, double gap, double px, double py, double mu) {
  t.c.push_back(Contact{i, j, nx, ny, ri, rj, 0, 0, 0, 0, mu});
  t.key.push_back(key);
  t.gap.push_back(gap);
  t.px.push_back(px);
  t.py.push_back(py);
}
}  // namespace

DetectStats detect_contacts(const World& w, double alert, double reach, CellGrid& grid,
                            const ContactTable& old, ContactTable& t) {
  DetectStats st;
  t.clear();
  const std::size_t n = w.n();
  if (n == 0) return st;
  double rmax = *std::max_element(w.r.begin(), w.r.end());
  grid.build(w.x, w.y, 2.0 * rmax + alert * rmax + reach);

  std::vector<std::pair<std::int32_t, double>> near;  // (j, gap) of grain i, sorted by j
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = w.x[i], yi = w.y[i], ri = w.r[i];
    near.clear();
    st.pairs_tested += grid.for_neighbours(i, [&](std::size_t j) {
      double dx = w.x[j] - xi, dy = w.y[j] - yi;
      double lim = ri + w.r[j] + alert * std::min(ri, w.r[j]) + reach;
      double d2 = dx * dx + dy * dy;
      if (d2 <= lim * lim) near.emplace_back(static_cast<std::int32_t>(j), std::sqrt(d2));
    });
    std::sort(near.begin(), near.end());
    const std::uint64_t hi = static_cast<std::uint64_t>(w.id[i]) << 32;
    for (auto& [j, d] : near) {
      double rj = w.r[j];
      if (d <= 0) continue;  // coincident centres: no normal (cannot happen in valid input)
      double nx = (w.x[j] - xi) / d, ny = (w.y[j] - yi) / d;
      double g = d - ri - rj;
      // Contact point in the middle of the gap (or overlap): lever arms r + g/2.
      double li = ri + 0.5 * g, lj = rj + 0.5 * g;
      push(t, hi | static_cast<std::uint64_t>(w.id[j]), static_cast<int>(i), j, nx, ny, li, lj,
           g, xi + li * nx, yi + li * ny, w.mu);
    }
    // Walls in id order -1, -2, -3, -4; n points from the grain to the wall.
    const double lim = alert * ri + reach;
    const int wb = static_cast<int>(n);
    double g;
    if ((g = yi - ri) <= lim)
      push(t, hi | (kWallKey + kFloor), static_cast<int>(i), wb + kFloor, 0, -1, ri + g, 0, g,
           xi, 0.0, w.wall_mu);
    if ((g = xi - ri) <= lim)
      push(t, hi | (kWallKey + kLeft), static_cast<int>(i), wb + kLeft, -1, 0, ri + g, 0, g, 0.0,
           yi, w.wall_mu);
    if ((g = w.width - xi - ri) <= lim)
      push(t, hi | (kWallKey + kRight), static_cast<int>(i), wb + kRight, 1, 0, ri + g, 0, g,
           w.width, yi, w.wall_mu);
    if (w.has_piston && (g = w.piston_y - yi - ri) <= lim)
      push(t, hi | (kWallKey + kPiston), static_cast<int>(i), wb + kPiston, 0, 1, ri + g, 0, g,
           xi, w.piston_y, w.wall_mu);
  }
  t.id_limit = w.next_id;
  // Warm start: both tables are sorted by key, so one merge pass finds persisting pairs.
  std::size_t k = 0;
  for (std::size_t a = 0; a < t.size(); ++a) {
    while (k < old.size() && old.key[k] < t.key[a]) ++k;
    if (k < old.size() && old.key[k] == t.key[a]) {
      t.c[a].rn = old.c[k].rn;
      t.c[a].rt = old.c[k].rt;
    } else if (t.gap[a] < -1e-6 * w.r[t.c[a].i] && old.id_limit > 0 &&
               w.id[t.c[a].i] < old.id_limit &&
               (static_cast<std::size_t>(t.c[a].j) >= n || w.id[t.c[a].j] < old.id_limit)) {
      // A new pair of grains that existed last step, already overlapping: it was missed.
      // (Fragments inherit their parent's contacts, overlap included: not counted.)
      ++st.new_overlaps;
      st.worst_new_overlap = std::max(st.worst_new_overlap, -t.gap[a]);
    }
  }
  return st;
}

}  // namespace dem2d
