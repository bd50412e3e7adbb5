#include "fc2d.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "bipotential.hpp"
#include "json.hpp"
#include "pyfmt.hpp"

namespace dem2d {

std::vector<double> Fc2dProblem::diag(int a) const {
  for (size_t k = 0; k < cols[a].size(); ++k)
    if (cols[a][k] == a)
      return {vals[a][4 * k], vals[a][4 * k + 1], vals[a][4 * k + 2], vals[a][4 * k + 3]};
  return {0, 0, 0, 0};
}

namespace {

// The 2x3 Jacobian of a contact on one of its bodies: u = G v_body.
struct Jac {
  int body;
  double g[2][3];
};

void contact_jacobians(const Contact& c, Jac& ji, Jac& jj) {
  const double tx = -c.ny, ty = c.nx;
  // u = (v_j - v_i).n, (v_j - v_i).t - rj w_j - ri w_i
  ji = {c.i, {{-c.nx, -c.ny, 0.0}, {-tx, -ty, -c.ri}}};
  jj = {c.j, {{c.nx, c.ny, 0.0}, {tx, ty, -c.rj}}};
}

}  // namespace

void write_fc2d(const std::string& path, const World& w, const ContactTable& t, double w_ref) {
  // Active set: contacts that free motion closes (q_n <= 0) or that carried an impulse at
  // the end of the last step (warm start). The others are open and stay out, as in a
  // Siconos problem built from predicted gaps.
  std::vector<int> active;
  for (std::size_t a = 0; a < t.size(); ++a)
    if (t.qn[a] <= 0 || t.c[a].rn != 0 || t.c[a].rt != 0 || std::getenv("DEM2D_DUMP_ALL"))
      active.push_back(static_cast<int>(a));
  const int nc = static_cast<int>(active.size());
  // Contacts of each body, then W_ab = sum over shared bodies G_a M^-1 G_b^T.
  std::map<int, std::vector<std::pair<int, Jac>>> by_body;
  for (int k = 0; k < nc; ++k) {
    Jac ji, jj;
    contact_jacobians(t.c[active[k]], ji, jj);
    for (const Jac& j : {ji, jj}) {
      const Body& b = w.body[j.body];
      if (b.imx == 0 && b.imy == 0 && b.iI == 0) continue;  // fixed wall
      by_body[j.body].push_back({k, j});
    }
  }
  std::vector<std::map<int, std::array<double, 4>>> rows(nc);
  for (auto& [body, list] : by_body) {
    const Body& b = w.body[body];
    const double im[3] = {b.imx, b.imy, b.iI};
    for (auto& [ka, ja] : list)
      for (auto& [kb, jb] : list) {
        auto& blk = rows[ka][kb];  // row-major nn nt tn tt
        for (int p = 0; p < 2; ++p)
          for (int q = 0; q < 2; ++q) {
            double s = 0;
            for (int d = 0; d < 3; ++d) s += ja.g[p][d] * im[d] * jb.g[q][d];
            blk[2 * p + q] += s / w_ref;
          }
      }
  }
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": " + std::strerror(errno));
  std::fprintf(f, "2\n%d\n", nc);
  // NumericsMatrix, storage 1 (sparse block), 2nc x 2nc.
  std::fprintf(f, "1\n%d\n%d\n", 2 * nc, 2 * nc);
  size_t nblocks = 0;
  for (auto& r : rows) nblocks += r.size();
  std::fprintf(f, "%zu\n", nblocks);
  if (nblocks > 0) {
    std::fprintf(f, "%d\n%d\n", nc, nc);
    for (int k = 0; k < nc; ++k) std::fprintf(f, "%d\t", 2 * (k + 1));
    std::fprintf(f, "\n");
    for (int k = 0; k < nc; ++k) std::fprintf(f, "%d\t", 2 * (k + 1));
    std::fprintf(f, "\n%d\n%zu\n", nc + 1, nblocks);
    size_t acc = 0;
    for (int k = 0; k < nc; ++k) {
      std::fprintf(f, "%zu\t", acc);
      acc += rows[k].size();
    }
    std::fprintf(f, "%zu\t\n", acc);
    for (auto& r : rows)
      for (auto& [col, blk] : r) std::fprintf(f, "%d\t", col);
    std::fprintf(f, "\n");
    size_t num = 0;
    for (auto& r : rows)
      for (auto& [col, blk] : r) {
        std::fprintf(f, "%zu\n", num++);
        // Siconos blocks are column-major: (0,0) (1,0) (0,1) (1,1).
        for (int e : {0, 2, 1, 3}) std::fprintf(f, "%32.24e\n", blk[e]);
      }
  }
  for (int k = 0; k < nc; ++k)
    std::fprintf(f, "%32.24e %32.24e ", t.qn[active[k]], t.qt[active[k]]);
  std::fprintf(f, "\n");
  for (int k = 0; k < nc; ++k) std::fprintf(f, "%32.24e ", t.c[active[k]].mu);
  std::fprintf(f, "\n");
  std::fclose(f);
  // Sidecar: what the numbers mean and the start impulses (the stepper's warm start).
  Json m = Json::object();
  m["format"] = "Siconos FrictionContactProblem text (frictionContact_printInFile), dimension 2, W in sparse-block storage";
  m["convention"] = "per contact [n, t]; u = W r + q; n from grain i to j; t = (-n_y, n_x)";
  m["impulse_scale_w_ref"] = w_ref;
  m["units"] = "r_file = w_ref * r (impulse N s times w_ref 1/kg: m/s); W_file = W / w_ref; q in m/s (gap shift included)";
  m["contacts"] = nc;
  Json ids = Json::array(), r0 = Json::array();
  for (int a : active) {
    const std::uint64_t key = t.key[a], lo = key & 0xffffffffu;
    Json pair = Json::array();
    pair.push_back(static_cast<long long>(key >> 32));
    pair.push_back(lo >= 0xfffffff0u ? static_cast<long long>(wall_id(static_cast<int>(lo - 0xfffffff0u)))
                                : static_cast<long long>(lo));
    ids.push_back(pair);
    r0.push_back(t.c[a].rn * w_ref);
    r0.push_back(t.c[a].rt * w_ref);
  }
  m["pairs"] = ids;
  m["warm_start"] = r0;
  std::ofstream(path + ".json") << json_text(m) << "\n";
}

namespace {

struct Reader {
  std::istream& in;
  std::string token() {
    std::string s;
    if (!(in >> s)) throw std::runtime_error("unexpected end of file");
    return s;
  }
  long integer() { return std::stol(token()); }
  double number() { return std::strtod(token().c_str(), nullptr); }
};

void add_entry(std::vector<std::map<int, std::array<double, 4>>>& rows, long i, long j, double v) {
  auto& blk = rows.at(i / 2)[static_cast<int>(j / 2)];
  blk[2 * (i % 2) + (j % 2)] += v;
}

}  // namespace

Fc2dProblem read_fc2d(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error(path + ": cannot read");
  Reader rd{file};
  const long dim = rd.integer(), nc = rd.integer();
  if (dim != 2) throw std::runtime_error(path + ": dimension " + std::to_string(dim) + ", expected 2");
  const long storage = rd.integer(), size0 = rd.integer(), size1 = rd.integer();
  if (size0 != 2 * nc || size1 != 2 * nc)
    throw std::runtime_error(path + ": W is " + std::to_string(size0) + "x" + std::to_string(size1));
  std::vector<std::map<int, std::array<double, 4>>> rows(nc);
  if (storage == 0) {  // dense, column-major
    rd.integer();
    rd.integer();
    for (long c = 0; c < size1; ++c)
      for (long r = 0; r < size0; ++r) {
        const double v = rd.number();
        if (v != 0) add_entry(rows, r, c, v);
      }
  } else if (storage == 1) {  // sparse block
    const long nb = rd.integer();
    if (nb > 0) {
      const long bn0 = rd.integer(), bn1 = rd.integer();
      std::vector<long> bs0(bn0), bs1(bn1);
      for (auto& v : bs0) v = rd.integer();
      for (auto& v : bs1) v = rd.integer();
      const long f1 = rd.integer(), f2 = rd.integer();
      std::vector<long> i1(f1), i2(f2);
      for (auto& v : i1) v = rd.integer();
      for (auto& v : i2) v = rd.integer();
      for (long row = 0; row + 1 < f1; ++row)
        for (long blk = i1[row]; blk < i1[row + 1]; ++blk) {
          const long col = i2[blk];
          const long nr = bs0[row] - (row ? bs0[row - 1] : 0);
          const long ncl = bs1[col] - (col ? bs1[col - 1] : 0);
          const long r0 = row ? bs0[row - 1] : 0, c0 = col ? bs1[col - 1] : 0;
          rd.integer();  // block number
          for (long k = 0; k < nr * ncl; ++k) {
            const double v = rd.number();
            if (v != 0) add_entry(rows, r0 + k % nr, c0 + k / nr, v);  // column-major block
          }
        }
    }
  } else if (storage == 2) {  // sparse (CSparse print: CSC or triplet)
    rd.integer();  // origin
    std::string line;
    std::getline(file, line);
    std::getline(file, line);  // "CSparse Version ..."
    std::getline(file, line);  // "m-by-n, nzmax: ..." or "triplet: ..."
    const bool triplet = line.rfind("triplet:", 0) == 0;
    if (triplet) {
      long nz = 0;
      auto p = line.find("nnz:");
      if (p != std::string::npos) nz = std::stol(line.substr(p + 4));
      for (long k = 0; k < nz; ++k) {
        long i = rd.integer(), j = rd.integer();
        rd.token();  // ":"
        add_entry(rows, i, j, rd.number());
      }
    } else {
      for (long c = 0; c < size1; ++c) {
        std::getline(file, line);  // "    col c : locations a to b"
        long a = 0, b = -1;
        if (std::sscanf(line.c_str(), " col %*d : locations %ld to %ld", &a, &b) != 2)
          throw std::runtime_error(path + ": bad column line: " + line);
        for (long k = a; k <= b; ++k) {
          std::getline(file, line);
          long i = 0;
          double v = 0;
          if (std::sscanf(line.c_str(), " %ld : %lf", &i, &v) != 2)
            throw std::runtime_error(path + ": bad entry line: " + line);
          add_entry(rows, i, c, v);
        }
      }
    }
  } else {
    throw std::runtime_error(path + ": unknown matrix storage " + std::to_string(storage));
  }
  Fc2dProblem p;
  p.contacts = static_cast<int>(nc);
  p.q.resize(2 * nc);
  for (auto& v : p.q) v = rd.number();
  p.mu.resize(nc);
  for (auto& v : p.mu) v = rd.number();
  p.cols.resize(nc);
  p.vals.resize(nc);
  for (long a = 0; a < nc; ++a)
    for (auto& [col, blk] : rows[a]) {
      p.cols[a].push_back(col);
      p.vals[a].insert(p.vals[a].end(), blk.begin(), blk.end());
    }
  return p;
}

void fc2d_row(const Fc2dProblem& p, const std::vector<double>& r, int a, double& un,
              double& ut) {
  un = p.q[2 * a];
  ut = p.q[2 * a + 1];
  const auto& cols = p.cols[a];
  const double* v = p.vals[a].data();
  for (size_t k = 0; k < cols.size(); ++k) {
    const double rn = r[2 * cols[k]], rt = r[2 * cols[k] + 1];
    un += v[4 * k] * rn + v[4 * k + 1] * rt;
    ut += v[4 * k + 2] * rn + v[4 * k + 3] * rt;
  }
}

double fc2d_residual(const Fc2dProblem& p, const std::vector<double>& r, std::vector<double>* u_out) {
  double se = 0, sq = 0, sr = 0, su = 0;
  if (u_out) u_out->resize(2 * p.contacts);
  for (int a = 0; a < p.contacts; ++a) {
    double un, ut;
    fc2d_row(p, r, a, un, ut);
    if (u_out) {
      (*u_out)[2 * a] = un;
      (*u_out)[2 * a + 1] = ut;
    }
    const double mu = p.mu[a], rn = r[2 * a], rt = r[2 * a + 1];
    double pn, pt;
    project_cone(rn - (un + mu * std::fabs(ut)), rt - ut, mu, pn, pt);
    se += (rn - pn) * (rn - pn) + (rt - pt) * (rt - pt);
    sq += p.q[2 * a] * p.q[2 * a] + p.q[2 * a + 1] * p.q[2 * a + 1];
    sr += rn * rn + rt * rt;
    su += un * un + ut * ut;
  }
  const double scale = std::max({std::sqrt(sq), std::sqrt(sr), std::sqrt(su)});
  return scale > 0 ? std::sqrt(se) / scale : 0.0;
}

double fc2d_w_residual(const Fc2dProblem& p, const std::vector<double>& r) {
  double se = 0, sc = 0, sq = 0, sw = 0, su = 0;
  for (int a = 0; a < p.contacts; ++a) {
    double un, ut;
    fc2d_row(p, r, a, un, ut);
    const double mu = p.mu[a], rn = r[2 * a], rt = r[2 * a + 1];
    double pn, pt;
    project_cone(rn - (un + mu * std::fabs(ut)), rt - ut, mu, pn, pt);
    se += (rn - pn) * (rn - pn) + (rt - pt) * (rt - pt);
    if (un < 0) sc += un * un;
    const double qn = p.q[2 * a], qt = p.q[2 * a + 1];
    sq += qn * qn + qt * qt;
    sw += (un - qn) * (un - qn) + (ut - qt) * (ut - qt);
    su += un * un + ut * ut;
  }
  const double scale = std::max({std::sqrt(sq), std::sqrt(sw), std::sqrt(su)});
  return scale > 0 ? std::max(std::sqrt(se), std::sqrt(sc)) / scale : 0.0;
}

}  // namespace dem2d
