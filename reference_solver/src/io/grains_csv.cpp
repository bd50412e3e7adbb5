#include "grains_csv.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "errors.hpp"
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

// One line through Python's csv.reader (default dialect: ',' and '"' quoting).
std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false, at_start = true;
  for (size_t k = 0; k < line.size(); ++k) {
    char c = line[k];
    if (quoted) {
      if (c == '"') {
        if (k + 1 < line.size() && line[k + 1] == '"') {
          cur += '"';
          ++k;
        } else {
          quoted = false;
        }
      } else {
        cur += c;
      }
    } else if (c == '"' && at_start) {
      quoted = true;
      at_start = false;
    } else if (c == ',') {
      cells.push_back(cur);
      cur.clear();
      at_start = true;
    } else if (c == '\n' || c == '\r') {
      // end of record
    } else {
      cur += c;
      at_start = false;
    }
  }
  cells.push_back(cur);
  return cells;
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
    auto cells = csv_cells(line);
    for (auto& c : cells) c = strip(c);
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
      if (!py_float(cells[k], v))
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
  size_t n = r.size();
  if (n < 2) return false;
  double rmax = *std::max_element(r.begin(), r.end());
  double x0 = *std::min_element(x.begin(), x.end()), y0 = *std::min_element(y.begin(), y.end());
  double x1 = *std::max_element(x.begin(), x.end()), y1 = *std::max_element(y.begin(), y.end());
  // Cells of at least 2 rmax and at most about 2n + 1 of them, however far apart the
  // grains are (a fixed cap per axis let two distant grains ask for 4e9 cells).
  double cs = std::max(2.0 * rmax, std::sqrt((x1 - x0 + 2.0 * rmax) * (y1 - y0 + 2.0 * rmax) /
                                             (2.0 * static_cast<double>(n) + 1.0)));
  auto cells_along = [&](double extent) {
    const double v = extent / cs;
    return v < 4.0 * static_cast<double>(n) + 4.0 ? static_cast<long>(v) + 1 : -1L;
  };
  long nx = cells_along(x1 - x0), ny = cells_along(y1 - y0);
  if (nx < 0 || ny < 0 || !std::isfinite(cs)) {  // extents beyond double range: one cell
    nx = ny = 1;
    cs = HUGE_VAL;
  }
  std::vector<long> cell(n), start(nx * ny + 1, 0), order(n);
  for (size_t k = 0; k < n; ++k) {
    long cx = std::min(nx - 1, static_cast<long>((x[k] - x0) / cs));
    long cy = std::min(ny - 1, static_cast<long>((y[k] - y0) / cs));
    cell[k] = cy * nx + cx;
    start[cell[k] + 1]++;
  }
  for (long c = 0; c < nx * ny; ++c) start[c + 1] += start[c];
  std::vector<long> fill(start.begin(), start.end() - 1);
  for (size_t k = 0; k < n; ++k) order[fill[cell[k]]++] = static_cast<long>(k);
  bool found = false;
  for (size_t i = 0; i < n; ++i) {
    long cx = cell[i] % nx, cy = cell[i] / nx;
    for (long dy = -1; dy <= 1; ++dy)
      for (long dx = -1; dx <= 1; ++dx) {
        long ax = cx + dx, ay = cy + dy;
        if (ax < 0 || ay < 0 || ax >= nx || ay >= ny) continue;
        long c = ay * nx + ax;
        for (long q = start[c]; q < start[c + 1]; ++q) {
          size_t j = static_cast<size_t>(order[q]);
          if (j <= i) continue;
          double s = r[i] + r[j];
          double over = s - std::hypot(x[i] - x[j], y[i] - y[j]);
          if (over > tol * s && (!found || i < bi || (i == bi && j < bj))) {
            found = true;
            bi = i;
            bj = j;
            bover = over;
          }
        }
      }
    if (found) return true;  // pairs are scanned by increasing i
  }
  return found;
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
