// Test helpers: scenes from text, runs into temporary folders, file comparison.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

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

}  // namespace dem2d_test
