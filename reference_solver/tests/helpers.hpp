// Test helpers: scenes from text, runs into temporary folders, file comparison.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "run.hpp"
#include "scene.hpp"
#include "simulation.hpp"

namespace dem2d_test {

// Temporary folders, removed when the test program exits.
struct TempDirs {
  std::vector<std::string> dirs;
  ~TempDirs() {
    for (auto& d : dirs) {
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
    }
  }
};

inline std::string temp_dir() {
  static TempDirs all;
  char tmpl[] = "/tmp/dem2d_test_XXXXXX";
  char* d = mkdtemp(tmpl);
  if (!d) return "/tmp";
  all.dirs.push_back(d);
  return d;
}

inline std::string write_file(const std::string& dir, const std::string& name,
                              const std::string& text) {
  std::string p = dir + "/" + name;
  std::ofstream(p) << text;
  return p;
}

inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

inline dem2d::Scene scene_from_text(const std::string& text,
                                    const std::vector<std::string>& sets = {}) {
  std::string d = temp_dir();
  return dem2d::load_scene(write_file(d, "scene.toml", text), sets);
}

// Message of the SceneError a scene raises, or "" when it is valid.
inline std::string scene_error(const std::string& path, const std::vector<std::string>& sets = {}) {
  try {
    dem2d::load_scene(path, sets);
  } catch (const dem2d::SceneError& e) {
    return e.what();
  }
  return "";
}

inline double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

// Scenes more than one test file uses (10 mm thick discs of density 1000 in a box).
// One disc (radius 5 mm) resting on the floor of a 40 mm box.
inline const char* const kDiscScene = R"(name = "disc"
thickness = 0.01
gravity = [0.0, -9.81]
duration = 0.01
output_interval = 0.001
[material]
density = 1000.0
friction = 0.2
[box]
width = 0.04
[grains]
x = [0.02]
y = [0.005]
radius = [0.005]
)";

// One disc of the box's width squeezed by the velocity piston: no solution (a rigid jam).
inline const char* const kJamScene = R"(name = "jam"
thickness = 0.01
gravity = [0.0, -9.81]
duration = 0.0005
output_interval = 0.0001
[material]
density = 1000.0
friction = 0.2
[box]
width = 0.02
[piston]
y0 = 0.01
control = "velocity"
velocity = 0.5
[grains]
x = [0.01]
y = [0.005]
radius = [0.005]
)";

// Step `step` of scenes/verification/column.toml, dumped by `dem2d run --dump-problem`:
// the file's path ("" when the run failed).
inline std::string dump_column_step(int step) {
  std::string d = temp_dir();
  dem2d::RunOptions o;
  o.scene = "scenes/verification/column.toml";
  o.out = d + "/out";
  o.dump_steps = {step};
  o.dump_dir = d;
  if (dem2d::run_command(o) != 0) return "";
  return d + "/step" + std::to_string(step) + ".fc2d.dat";
}

}  // namespace dem2d_test
