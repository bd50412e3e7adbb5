// The grains of a scene: the CSV file and the initial geometry checks of
// comparison/grain_checks.py (positive radii, inside the box, below the piston,
// no overlap beyond round-off). The same file and place as the Python side's messages,
// in this file's words (tests/invalid_scenes/README.md).
#pragma once
#include <string>
#include <vector>

namespace dem2d {

struct Scene;

struct GrainsCsv {
  std::vector<double> x, y, radius;
  std::vector<long> line;  // file line of each grain (1-based)
  std::vector<std::string> comments;  // '#' lines, without the '#'
};

GrainsCsv read_grains_csv(const std::string& path);

void check_geometry(const GrainsCsv& g, const Scene& scene, double overlap_tolerance,
                    double wall_tolerance, const std::string& where, bool inline_grains);

// First overlapping pair (i < j, lexicographic) with r_i + r_j - d > tol*(r_i + r_j),
// found with a cell grid; returns false when there is none.
bool first_overlap(const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& r, double tol, size_t& i, size_t& j, double& over);

}  // namespace dem2d
