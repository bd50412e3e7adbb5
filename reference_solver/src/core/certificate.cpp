#include "certificate.hpp"

#include <glpk.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace dem2d {

namespace {
constexpr double kEquilibriumTol = 1e-10, kPowerTol = 1e-8;

// min c.y  s.t.  A y (= or <=) 0 (rows 0..nrows-1), sum y = 1, y >= 0. A in triplets
// (row, column, value), no duplicates. Returns false unless GLPK finds the optimum.
bool farkas_lp(int ncols, int nrows, const std::vector<int>& ri, const std::vector<int>& ci,
               const std::vector<double>& v, const std::vector<double>& cost, bool equality,
               std::vector<double>& y) {
  const int old = glp_term_out(GLP_OFF);
  glp_prob* P = glp_create_prob();
  glp_set_obj_dir(P, GLP_MIN);
  glp_add_rows(P, nrows + 1);
  for (int i = 1; i <= nrows; ++i) glp_set_row_bnds(P, i, equality ? GLP_FX : GLP_UP, 0.0, 0.0);
  glp_set_row_bnds(P, nrows + 1, GLP_FX, 1.0, 1.0);
  glp_add_cols(P, ncols);
  for (int j = 1; j <= ncols; ++j) {
    glp_set_col_bnds(P, j, GLP_LO, 0.0, 0.0);
    glp_set_obj_coef(P, j, cost[j - 1]);
  }
  // GLPK's arrays are 1-based (element 0 unused).
  std::vector<int> ia(1, 0), ja(1, 0);
  std::vector<double> ar(1, 0.0);
  for (std::size_t e = 0; e < v.size(); ++e) {
    ia.push_back(ri[e] + 1);
    ja.push_back(ci[e] + 1);
    ar.push_back(v[e]);
  }
  for (int j = 1; j <= ncols; ++j) {
    ia.push_back(nrows + 1);
    ja.push_back(j);
    ar.push_back(1.0);
  }
  glp_load_matrix(P, static_cast<int>(ar.size()) - 1, ia.data(), ja.data(), ar.data());
  glp_scale_prob(P, GLP_SF_AUTO);
  glp_adv_basis(P, 0);
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  const bool ok = glp_simplex(P, &parm) == 0 && glp_get_status(P) == GLP_OPT;
  y.assign(ncols, 0.0);
  if (ok)
    for (int j = 1; j <= ncols; ++j) y[j - 1] = std::max(glp_get_col_prim(P, j), 0.0);
  glp_delete_prob(P);
  glp_term_out(old);
  return ok;
}

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// The verdict from the independently computed numbers.
void conclude(Certificate& cert, double qscale) {
  const double ymax = cert.y.empty() ? 0.0 : *std::max_element(cert.y.begin(), cert.y.end());
  int support = 0;
  for (double v : cert.y) support += v > 1e-12 * ymax;
  if (!cert.lp_optimal) {
    cert.summary = "no certificate: no y >= 0 balances the free DOFs (the LP is infeasible)";
    return;
  }
  cert.infeasible = cert.equilibrium_error <= kEquilibriumTol && cert.power < -kPowerTol * qscale;
  if (cert.infeasible)
    cert.summary = fmt("infeasible: a ray on %.0f contacts with q.y = %.6g m/s (sum y = 1), "
                       "equilibrium error %.2g, verified in double precision",
                       support, cert.power, cert.equilibrium_error);
  else if (cert.power >= -kPowerTol * qscale)
    cert.summary = fmt("no certificate: min q.y = %.6g m/s over the balanced rays (>= 0)",
                       cert.power);
  else
    cert.summary = fmt("no certificate: the LP's ray (q.y = %.6g m/s) fails the check, "
                       "equilibrium error %.2g", cert.power, cert.equilibrium_error);
}
}  // namespace

Certificate normal_infeasibility(const std::vector<Contact>& cs, const Body* b,
                                 std::size_t nb) {
  Certificate cert;
  const int m = static_cast<int>(cs.size());
  if (m == 0) {
    cert.summary = "no certificate: no contacts";
    return cert;
  }
  // Rows: the free translational DOFs (positive inverse mass).
  std::vector<int> row(2 * nb, -1);
  int nrows = 0;
  for (std::size_t k = 0; k < nb; ++k) {
    if (b[k].imx > 0) row[2 * k] = nrows++;
    if (b[k].imy > 0) row[2 * k + 1] = nrows++;
  }
  std::vector<int> ri, ci;
  std::vector<double> v, qbar(m, 0.0);
  for (int a = 0; a < m; ++a) {
    const Contact& c = cs[a];
    qbar[a] = c.shift;
    // u_n = (v_j - v_i).n + shift: +n on j, -n on i.
    for (const auto& [body, sign] : {std::pair<int, double>{c.i, -1.0}, {c.j, 1.0}}) {
      const double h[2] = {sign * c.nx, sign * c.ny}, vel[2] = {b[body].vx, b[body].vy};
      for (int d = 0; d < 2; ++d) {
        const int rw = row[2 * body + d];
        if (rw >= 0) {
          if (h[d] != 0) ri.push_back(rw), ci.push_back(a), v.push_back(h[d]);
        } else {
          qbar[a] += h[d] * vel[d];  // imposed motion (or a fixed wall: 0)
        }
      }
    }
  }
  cert.lp_optimal = farkas_lp(m, nrows, ri, ci, v, qbar, true, cert.y);
  // The check, afresh: H_free^T y and qbar.y.
  std::vector<double> e(nrows, 0.0);
  for (std::size_t k = 0; k < v.size(); ++k) e[ri[k]] += v[k] * cert.y[ci[k]];
  double emax = 0, ymax = 0, qscale = 0;
  cert.power = 0;
  for (int a = 0; a < m; ++a) {
    cert.power += qbar[a] * cert.y[a];
    ymax = std::max(ymax, cert.y[a]);
    qscale = std::max(qscale, std::fabs(qbar[a]));
  }
  for (double x : e) emax = std::max(emax, std::fabs(x));
  cert.equilibrium_error = ymax > 0 ? emax / ymax : 0.0;
  conclude(cert, qscale);
  return cert;
}

Certificate normal_infeasibility(const Fc2dProblem& p) {
  Certificate cert;
  const int m = p.contacts;
  if (m == 0) {
    cert.summary = "no certificate: no contacts";
    return cert;
  }
  // Gale: rows b, sum_a W_nn(b, a) y_a <= 0.
  std::vector<int> ri, ci;
  std::vector<double> v, qn(m);
  double wmax = 0;
  for (int b = 0; b < m; ++b) {
    qn[b] = p.q[2 * b];
    for (std::size_t k = 0; k < p.cols[b].size(); ++k) {
      const double wnn = p.vals[b][4 * k];
      for (int e = 0; e < 4; ++e) wmax = std::max(wmax, std::fabs(p.vals[b][4 * k + e]));
      if (wnn != 0) ri.push_back(b), ci.push_back(p.cols[b][k]), v.push_back(wnn);
    }
  }
  cert.lp_optimal = farkas_lp(m, m, ri, ci, v, qn, false, cert.y);
  // The check: the whole column W_{., n} y (n and t rows) must vanish.
  double emax = 0, ymax = 0, qscale = 0;
  cert.power = 0;
  for (int b = 0; b < m; ++b) {
    double en = 0, et = 0;
    for (std::size_t k = 0; k < p.cols[b].size(); ++k) {
      const double ya = cert.y[p.cols[b][k]];
      en += p.vals[b][4 * k] * ya;
      et += p.vals[b][4 * k + 2] * ya;
    }
    emax = std::max({emax, std::fabs(en), std::fabs(et)});
    cert.power += qn[b] * cert.y[b];
    ymax = std::max(ymax, cert.y[b]);
    qscale = std::max(qscale, std::fabs(qn[b]));
  }
  cert.equilibrium_error = ymax > 0 && wmax > 0 ? emax / (wmax * ymax) : 0.0;
  conclude(cert, qscale);
  return cert;
}

}  // namespace dem2d
