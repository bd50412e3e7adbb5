#include "fc2d_newton.hpp"

#include <algorithm>

#include "bipotential.hpp"

namespace dem2d {

FcSystem fc_system(const Fc2dProblem& p) {
  FcSystem s;
  const int m = p.contacts;
  std::vector<Eigen::Triplet<double>> t;
  for (int a = 0; a < m; ++a)
    for (std::size_t k = 0; k < p.cols[a].size(); ++k)
      for (int e = 0; e < 4; ++e) {
        const double v = p.vals[a][4 * k + e];
        if (v != 0) t.emplace_back(2 * a + e / 2, 2 * p.cols[a][k] + e % 2, v);
      }
  s.W.resize(2 * m, 2 * m);
  s.W.setFromTriplets(t.begin(), t.end());
  s.q = p.q;
  s.mu = p.mu;
  return s;
}

void fc_sweep(const Fc2dProblem& p, std::vector<double>& r, double gamma) {
  for (int a = 0; a < p.contacts; ++a) {
    double un = p.q[2 * a], ut = p.q[2 * a + 1], wnn = 0;
    for (std::size_t k = 0; k < p.cols[a].size(); ++k) {
      const int b = p.cols[a][k];
      const double* v = &p.vals[a][4 * k];
      un += v[0] * r[2 * b] + v[1] * r[2 * b + 1];
      ut += v[2] * r[2 * b] + v[3] * r[2 * b + 1];
      if (b == a) wnn = v[0];
    }
    if (wnn > 0) bipotential_step(un, ut, p.mu[a], gamma / wnn, r[2 * a], r[2 * a + 1]);
  }
}

NewtonResult fc2d_newton(const Fc2dProblem& p, std::vector<double>& r, const NewtonKnobs& k,
                         double gs_gamma) {
  const FcSystem s = fc_system(p);
  // Both residuals: the shared one alone passes a jam's growing self-stress (fc2d.hpp).
  auto residual = [&](const std::vector<double>& x) {
    return std::max(fc2d_residual(p, x), fc2d_w_residual(p, x));
  };
  auto sweeps = [&](std::vector<double>& x, int n) {
    for (int i = 0; i < n; ++i) fc_sweep(p, x, gs_gamma);
  };
  return newton_iterate(s, r, k, residual, sweeps);
}

}  // namespace dem2d
