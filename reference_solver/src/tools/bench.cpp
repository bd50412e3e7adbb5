#include "bench.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <string>

#include "json.hpp"
#include "run.hpp"
#include "scene.hpp"
#include "simulation.hpp"

namespace dem2d {

// Peak resident memory of this process (VmHWM, kB). Not getrusage's ru_maxrss: after a
// fork from a large parent (a Python bench driver) it reports the parent's high-water mark.
static long peak_rss_kb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

int bench_step_command(const std::vector<std::string>& a) {
  std::string scene_path;
  std::vector<std::string> sets;
  long steps = 100, warmup = 10, sweeps = 0;
  try {
    for (size_t k = 0; k < a.size(); ++k) {
      auto val = [&]() -> std::string {
        if (k + 1 >= a.size()) throw std::invalid_argument(a[k] + " needs a value");
        return a[++k];
      };
      if (a[k] == "--set") sets.push_back(val());
      else if (a[k] == "--steps") steps = std::stol(val());
      else if (a[k] == "--warmup") warmup = std::stol(val());
      else if (a[k] == "--sweeps") sweeps = std::stol(val());
      else if (!a[k].empty() && a[k][0] == '-') throw std::invalid_argument("unknown option " + a[k]);
      else scene_path = a[k];
    }
    if (scene_path.empty()) throw std::invalid_argument("a scene is required");
  } catch (const std::exception& e) {
    std::cerr << "dem2d bench-step: " << e.what() << "\n";
    return 2;
  }
  Scene sc;
  try {
    sc = load_scene(scene_path, sets);
  } catch (const SceneError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  Parameters p = parameters_from_scene(sc);
  p.frag.enabled = false;  // the cost of the mechanics, on a fixed set of grains
  Simulation sim(world_from_scene(sc), p);
  StepRecord rec;
  for (long s = 0; s < warmup; ++s)
    if (!sim.advance(rec)) break;
  if (sweeps > 0) {
    StepParams sp = p.step;
    sp.fixed_sweeps = true;
    sp.max_iterations = static_cast<int>(sweeps);
    sim.stepper().set_params(sp);
  }
  double t_detect = 0, t_solve = 0, contact_sweeps = 0, contacts = 0, iters = 0;
  long done = 0, nc = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long s = 0; s < steps; ++s) {
    rec.info = sim.stepper().step(sim.time(), true);
    if (!rec.info.solve.finite) break;
    ++done;
    t_detect += rec.info.t_detect;
    t_solve += rec.info.t_solve;
    const double nct = static_cast<double>(sim.stepper().contacts().size());
    contacts += nct;
    iters += rec.info.solve.iterations;
    contact_sweeps += nct * rec.info.solve.iterations;
    if (!rec.info.solve.converged) ++nc;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double n = static_cast<double>(sim.world().n());
  Json j = Json::object();
  j["engine_version"] = version_line();
  j["scene"] = sc.path;
  j["grains"] = static_cast<long>(sim.world().n());
  j["steps"] = done;
  j["fixed_sweeps"] = sweeps;
  j["mean_contacts"] = done ? contacts / done : 0.0;
  j["mean_iterations"] = done ? iters / done : 0.0;
  j["not_converged_steps"] = nc;
  j["wall_seconds"] = wall;
  j["seconds_per_step"] = done ? wall / done : 0.0;
  j["detect_ns_per_grain"] = done ? 1e9 * t_detect / (done * n) : 0.0;
  j["gs_ns_per_contact_iteration"] = contact_sweeps > 0 ? 1e9 * t_solve / contact_sweeps : 0.0;
  j["peak_rss_kb"] = peak_rss_kb();
  j["lanes"] = isa_name(best_isa());
  std::cout << json_text(j) << "\n";
  return 0;
}

}  // namespace dem2d
