#include "grains_csv.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "errors.hpp"
#include "grid.hpp"
#include "pyfmt.hpp"
#include "scene.hpp"

namespace dem2d {

namespace {

std::string strip(const std::string& s) {
  const char* ws = " \t\n\r\f\v";
  auto b = s.find_first_not_of(ws);
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(ws) - b + 1);
}

// Cells split at commas and stripped: the format has no quoting (numbers only).
std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> cells;
  for (std::size_t k = 0;;) {
    const std::size_t e = line.find(',', k);
    cells.push_back(strip(line.substr(k, e == std::string::npos ? std::string::npos : e - k)));
    if (e == std::string::npos) return cells;
    k = e + 1;
  }
}

}  // namespace

GrainsCsv read_grains_csv(const std::string& path) {
  std::string text = read_file(path);
  if (size_t bad = utf8_error(text); bad != std::string::npos) {
    char b[8];
    std::snprintf(b, sizeof b, "0x%02x", static_cast<unsigned char>(text[bad]));
    throw SceneError(path, std::nullopt,
                     "line " + std::to_string(std::count(text.begin(), text.begin() + bad, '\n') + 1) +
                         ": not UTF-8 text (byte " + b + ")");
  }
  GrainsCsv out;
  std::vector<std::string> header;
  const char* cols[] = {"x", "y", "radius"};
  std::vector<std::vector<double>> rows;
  long lineno = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    // Lines end at \n, \r\n or a lone \r, as Python's universal newlines split them.
    size_t e = text.find_first_of("\r\n", pos);
    if (e != std::string::npos && text[e] == '\r' && e + 1 < text.size() && text[e + 1] == '\n') ++e;
    std::string line = text.substr(pos, e == std::string::npos ? std::string::npos : e - pos + 1);
    pos = e == std::string::npos ? text.size() : e + 1;
    ++lineno;
    std::string st = strip(line);
    if (st.empty()) continue;
    if (st[0] == '#') {
      out.comments.push_back(st.substr(1));
      continue;
    }
    const auto cells = csv_cells(line);
    if (header.empty()) {
      header = cells;
      auto a = header;
      std::vector<std::string> b(cols, cols + 3);
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      if (a != b) {
        std::string got;
        for (size_t k = 0; k < header.size(); ++k) got += (k ? "," : "") + header[k];
        throw SceneError(path, std::nullopt,
                         "line " + std::to_string(lineno) + ": expected the header x,y,radius, got " + got);
      }
      continue;
    }
    if (cells.size() != header.size())
      throw SceneError(path, std::nullopt, "line " + std::to_string(lineno) + ": expected " +
                                               std::to_string(header.size()) + " values, got " +
                                               std::to_string(cells.size()));
    std::vector<double> row;
    for (size_t k = 0; k < cells.size(); ++k) {
      double v;
      if (!parse_decimal(cells[k], v))
        throw SceneError(path, std::nullopt, "line " + std::to_string(lineno) + ": " + header[k] +
                                                 ": expected a number, got \"" + cells[k] + "\"");
      if (!std::isfinite(v))
        throw SceneError(path, std::nullopt, "line " + std::to_string(lineno) + ": " + header[k] +
                                                 ": expected a finite number, got " + cells[k]);
      row.push_back(v);
    }
    rows.push_back(row);
    out.line.push_back(lineno);
  }
  if (header.empty() || rows.empty())
    throw SceneError(path, std::nullopt, "expected a header x,y,radius and at least one grain");
  for (auto& row : rows)
    for (size_t k = 0; k < header.size(); ++k) {
      if (header[k] == "x") out.x.push_back(row[k]);
      else if (header[k] == "y") out.y.push_back(row[k]);
      else out.radius.push_back(row[k]);
    }
  return out;
}

bool first_overlap(const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& r, double tol, size_t& bi, size_t& bj,
                   double& bover) {
  if (r.size() < 2) return false;
  CellGrid grid;  // cells of at least 2 rmax: every overlapping pair is in the 3x3 cells
  grid.build(x, y, 2.0 * *std::max_element(r.begin(), r.end()));
  for (size_t i = 0; i < r.size(); ++i) {
    bool found = false;
    grid.for_neighbours(i, [&](size_t j) {
      const double s = r[i] + r[j], over = s - std::hypot(x[i] - x[j], y[i] - y[j]);
      if (over > tol * s && (!found || j < bj)) {
        found = true;
        bi = i;
        bj = j;
        bover = over;
      }
    });
    if (found) return true;  // pairs by increasing i
  }
  return false;
}

void check_geometry(const GrainsCsv& g, const Scene& sc, double overlap_tolerance,
                    double wall_tolerance, const std::string& where, bool inline_grains) {
  const auto &x = g.x, &y = g.y, &r = g.radius;
  size_t n = r.size();
  auto label = [&](size_t i) {
    if (inline_grains) return "[grains] grain " + std::to_string(i);
    return "line " + std::to_string(g.line[i]) + ": grain " + std::to_string(i);
  };
  auto fail = [&](size_t i, const std::string& m) {
    throw SceneError(where, std::nullopt, label(i) + ": " + m);
  };
  for (size_t i = 0; i < n; ++i)
    if (!(r[i] > 0)) fail(i, "radius: expected a number > 0, got " + py_repr(r[i]));
  const toml::node& wv = sc.at("box.width");
  double width = as_double(wv);
  for (size_t i = 0; i < n; ++i)
    if (x[i] - r[i] < -wall_tolerance * r[i]) fail(i, "crosses the left wall x = 0 (expected inside the box)");
  for (size_t i = 0; i < n; ++i)
    if (x[i] + r[i] > width + wall_tolerance * r[i])
      fail(i, "crosses the right wall x = " + show(wv) + " (expected inside the box)");
  for (size_t i = 0; i < n; ++i)
    if (y[i] - r[i] < -wall_tolerance * r[i]) fail(i, "crosses the floor y = 0 (expected inside the box)");
  if (sc.has("piston.y0")) {
    const toml::node& yv = sc.at("piston.y0");
    double y0 = as_double(yv);
    for (size_t i = 0; i < n; ++i)
      if (y[i] + r[i] > y0 + wall_tolerance * r[i])
        fail(i, "top " + py_repr(y[i] + r[i]) + " is above the piston y0 = " + show(yv) +
                    " (expected below it)");
  }
  size_t i, j;
  double over;
  if (first_overlap(x, y, r, overlap_tolerance, i, j, over))
    fail(i, "overlaps grain " + std::to_string(j) + " by " + fmt_g(over, 3) +
                " m (expected at most touching)");
}

}  // namespace dem2d
