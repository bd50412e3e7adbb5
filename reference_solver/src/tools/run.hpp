// `dem2d run`: validate, simulate, write run output v1. Exit 0 ok, 3 unstable or not
// converged (folder complete), 2 bad input (nothing written).
#pragma once
#include <string>
#include <vector>

namespace dem2d {

struct RunOptions {
  std::string scene, out;
  std::vector<std::string> sets;
  std::vector<long> dump_steps;  // --dump-problem: steps whose local problem is written
  std::string dump_dir;
};

int run_command(const RunOptions& o);
std::string version_line();

}  // namespace dem2d
