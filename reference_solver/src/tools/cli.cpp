#include "cli.hpp"

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "bench.hpp"
#include "local_solve.hpp"
#include "pack.hpp"
#include "run.hpp"
#include "scene.hpp"
#include "version.hpp"

namespace dem2d {

namespace {

struct Args {
  std::vector<std::string> positional, sets;
  std::string out;
};

int usage() {
  std::cerr <<
      "usage: dem2d run SCENE.toml --out DIR [--set key.path=value ...] [--dump-problem STEP[,STEP...] DIR]\n"
      "       dem2d check SCENE.toml [--set key.path=value ...]\n"
      "       dem2d pack --n N --radius R [--radius-max R2 | --radii FILE] --width W --seed S --out GRAINS.csv\n"
      "                  [--density --friction --thickness --gravity --fraction --dt --tolerance\n"
      "                   --max-iterations --rest-speed --rest-steps --max-time --seat-pressure P\n                   --scene-out S.toml --quiet]\n"
      "       dem2d tile GRAINS.csv --copies K --width W --out OUT.csv [--scene-out S.toml]\n"
      "       dem2d bench-step SCENE.toml [--set ...] [--steps N] [--warmup M] [--sweeps K]\n"
      "       dem2d local-solve PROBLEM.dat [--tolerance T] [--max-iterations N] [--gamma G]\n"
      "                  [--local-iterations L] [--anderson M] [--out R.csv]\n"
      "                  [--newton | --newton-only] [--newton-max-iterations N] [--newton-gamma G]\n"
      "                  [--newton-reg F] [--newton-reg-min E] [--newton-reg-max E]\n"
      "                  [--newton-fallback-sweeps K] [--newton-nonmonotone M] [--newton-stall S]\n"
      "                  [--newton-line-search L] [--lemke] [--certificate]\n"
      "       dem2d --version\n"
      "exit status: 0 ok, 2 bad input, 3 unstable / not converged (run), not at rest (pack),\n"
      "             tolerance not reached (local-solve), 4 not reached and proven infeasible\n"
      "             (local-solve --certificate)\n";
  return 2;
}

int cmd_check(const std::vector<std::string>& argv) {
  std::vector<std::string> pos, sets;
  for (size_t k = 0; k < argv.size(); ++k) {
    if (argv[k] == "--set" && k + 1 < argv.size()) sets.push_back(argv[++k]);
    else pos.push_back(argv[k]);
  }
  if (pos.size() != 1) return usage();
  try {
    Scene s = load_scene(pos[0], sets);
    std::cout << s.path << ": ok, " << s.radius.size() << " grains, sha256 "
              << s.sha256.substr(0, 12) << "\n";
    for (auto& w : s.warnings) std::cout << "warning: " << w << "\n";
  } catch (const SceneError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  return 0;
}

int cmd_run(const std::vector<std::string>& argv) {
  RunOptions o;
  for (size_t k = 0; k < argv.size(); ++k) {
    const std::string& x = argv[k];
    if (x == "--set" && k + 1 < argv.size()) {
      o.sets.push_back(argv[++k]);
    } else if (x == "--out" && k + 1 < argv.size()) {
      o.out = argv[++k];
    } else if (x == "--dump-problem" && k + 2 < argv.size()) {
      std::string steps = argv[++k];
      o.dump_dir = argv[++k];
      size_t p = 0;
      try {
        while (p < steps.size()) {
          size_t e = steps.find(',', p);
          if (e == std::string::npos) e = steps.size();
          o.dump_steps.push_back(std::stol(steps.substr(p, e - p)));
          p = e + 1;
        }
      } catch (const std::exception&) {
        std::cerr << "dem2d run: --dump-problem expects steps like 100,200, got " << steps << "\n";
        return 2;
      }
    } else if (!x.empty() && x[0] == '-') {
      std::cerr << "dem2d run: unknown option " << x << "\n";
      return usage();
    } else {
      if (!o.scene.empty()) return usage();
      o.scene = x;
    }
  }
  if (o.scene.empty() || o.out.empty()) return usage();
  return run_command(o);
}

}  // namespace

int cli_main(int argc, char** argv) {
  std::vector<std::string> a(argv + 1, argv + argc);
  if (a.empty()) return usage();
  if (a[0] == "--version") {
    std::cout << version_line() << "\n";
    return 0;
  }
  std::vector<std::string> rest(a.begin() + 1, a.end());
  if (a[0] == "check") return cmd_check(rest);
  if (a[0] == "run") return cmd_run(rest);
  if (a[0] == "pack") return pack_command(rest);
  if (a[0] == "tile") return tile_command(rest);
  if (a[0] == "bench-step") return bench_step_command(rest);
  if (a[0] == "local-solve") return local_solve_command(rest);
  return usage();
}

}  // namespace dem2d
