#include "delassus.hpp"

namespace dem2d {

SparseRows delassus(const std::vector<Contact>& cs, const Body* b, std::size_t nb) {
  const int m = static_cast<int>(cs.size());
  // Per body, the contacts touching it with their blocks of H, in table order.
  std::vector<std::vector<std::pair<int, ContactJacobian>>> by_body(nb);
  for (int a = 0; a < m; ++a) {
    ContactJacobian ji, jj;
    contact_jacobians(cs[a], ji, jj);
    for (const ContactJacobian& j : {ji, jj}) {
      const Body& body = b[j.body];
      if (body.imx == 0 && body.imy == 0 && body.iI == 0) continue;
      by_body[j.body].push_back({a, j});
    }
  }
  std::vector<Eigen::Triplet<double>> t;
  for (std::size_t k = 0; k < nb; ++k) {
    const double im[3] = {b[k].imx, b[k].imy, b[k].iI};
    for (const auto& [ca, ja] : by_body[k])
      for (const auto& [cb, jb] : by_body[k])
        for (int p = 0; p < 2; ++p)
          for (int q = 0; q < 2; ++q) {
            double s = 0;
            for (int d = 0; d < 3; ++d) s += ja.g[p][d] * im[d] * jb.g[q][d];
            if (s != 0) t.emplace_back(2 * ca + p, 2 * cb + q, s);
          }
  }
  SparseRows W(2 * m, 2 * m);
  W.setFromTriplets(t.begin(), t.end());  // duplicates (two shared bodies) are summed
  return W;
}

}  // namespace dem2d
