#include "run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <optional>
#include <set>
#include <sys/utsname.h>
#include <thread>

#include "fc2d.hpp"
#include "interrupt.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "pyfmt.hpp"
#include "schema.hpp"
#include "scene.hpp"
#include "simulation.hpp"
#include "version.hpp"

namespace dem2d {

std::string version_line() {
  return std::string("dem2d ") + DEM2D_VERSION + " (git " + DEM2D_GIT + ", " +
         "g++ " + __VERSION__ + ")";
}

namespace {

std::string iso_utc_now() {
  std::time_t t = std::time(nullptr);
  std::tm tm;
  gmtime_r(&t, &tm);
  char b[64];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%S+00:00", &tm);
  return b;
}

Json host_info() {
  Json h = Json::object();
  struct utsname u;
  if (uname(&u) == 0) {
    h["machine"] = std::string(u.machine);
    h["node"] = std::string(u.nodename);
  }
  h["cpus"] = static_cast<long>(std::thread::hardware_concurrency());
  h["compiler"] = std::string("g++ ") + __VERSION__;
  return h;
}

// First step whose end time is >= t - dt/2, and never before the first step.
long step_for_time(double t, double dt) {
  return std::max(1L, static_cast<long>(std::ceil(t / dt - 0.5)));
}

// run.json's head: what ran, on which scene, with which parameters (run output v1).
Json run_head(const Scene& sc, double dt) {
  Json meta = Json::object();
  meta["format"] = 1;
  meta["engine"] = "reference";
  meta["engine_version"] = version_line();
  meta["scene"] = sc.path;
  meta["scene_sha256"] = sc.sha256;
  meta["grains_file"] = sc.grains_file ? Json(*sc.grains_file) : Json();
  meta["grains_sha256"] = sc.grains_sha256 ? Json(*sc.grains_sha256) : Json();
  meta["overrides"] = sc.overrides;
  Json par = Json::object();
  for (auto& [k, v] : sc.values) {
    const std::string prefix = "engine.reference.";
    if (k.compare(0, prefix.size(), prefix) != 0) continue;
    std::string leaf = k.substr(prefix.size());
    if (v->is_floating_point()) par[leaf] = v->as_floating_point()->get();
    else if (v->is_integer()) par[leaf] = static_cast<long long>(v->as_integer()->get());
    else if (v->is_boolean()) par[leaf] = v->as_boolean()->get();
    else par[leaf] = v->value_or(std::string());
  }
  meta["parameters"] = par;
  meta["dt"] = dt;
  meta["started"] = iso_utc_now();
  meta["host"] = host_info();
  return meta;
}

// What the run's steps did, counted as they go: run.json's stats and timing.
struct Tally {
  long not_converged = 0, total_iterations = 0, tunnelled = 0, breakages = 0;
  long newton_steps = 0, newton_converged = 0, newton_iterations = 0, checks_skipped = 0;
  long pivot_steps = 0, pivot_converged = 0, pivots = 0;
  long cold_started = 0, cold_used = 0;  // Newton's cold try ahead (timing: not results)
  double newton_seconds = 0, pivot_seconds = 0, contact_sweeps = 0, solve_seconds = 0;
  double max_pen = 0, worst_tunnel = 0, first_nc = -1, first_break = -1;
  // Where a run's wall time goes, phase by phase (timing.phases_seconds).
  double setup_seconds = 0, detect_seconds = 0, integrate_seconds = 0, stress_seconds = 0,
         fragment_seconds = 0, output_seconds = 0;
  // Where the solve's work goes, by how a step's Gauss-Seidel ended: converged, stopped
  // by the jam detector, or at the iteration cap (steps, sweeps, contact-sweeps, seconds).
  struct Ending { long steps = 0, sweeps = 0; double contact_sweeps = 0, seconds = 0; };
  Ending endings[3];
  static constexpr const char* kEndings[3] = {"converged", "jam_detected", "iteration_cap"};

  void count(const StepRecord& rec, double t, std::size_t contacts) {
    const SolveResult& sr = rec.info.solve;
    const double cs = static_cast<double>(sr.iterations) * static_cast<double>(contacts);
    total_iterations += sr.iterations;
    contact_sweeps += cs;
    solve_seconds += rec.info.t_solve;
    detect_seconds += rec.info.t_detect;
    integrate_seconds += rec.info.t_integrate;
    stress_seconds += rec.t_stress;
    fragment_seconds += rec.t_fragment;
    // how Gauss-Seidel ended (the Newton stage, when it ran, is counted apart)
    Ending& e = endings[rec.info.gs_converged ? 0 : (sr.jammed ? 1 : 2)];
    ++e.steps;
    e.sweeps += sr.iterations;
    e.contact_sweeps += cs;
    e.seconds += rec.info.t_solve;
    if (rec.info.newton_ran) {
      ++newton_steps;
      newton_converged += rec.info.newton.converged;
      newton_iterations += rec.info.newton.iterations;
      newton_seconds += rec.info.t_newton;
    }
    if (rec.info.pivot_ran) {
      ++pivot_steps;
      pivot_converged += rec.info.pivot.converged;
      pivots += rec.info.pivot.pivots;
      pivot_seconds += rec.info.pivot.seconds;
    }
    cold_started += rec.info.cold_ahead_started;
    cold_used += rec.info.cold_ahead_used;
    checks_skipped += rec.check_skipped;
    max_pen = std::max(max_pen, rec.info.penetration);
    tunnelled += rec.info.detect.new_overlaps;
    worst_tunnel = std::max(worst_tunnel, rec.info.detect.worst_new_overlap);
    if (!sr.converged) {
      ++not_converged;
      if (first_nc < 0) first_nc = t;
    }
    breakages += static_cast<long>(rec.breakages.size());
    if (!rec.breakages.empty() && first_break < 0) first_break = t;
  }

  Json stats(const World& w, long steps_done) const {
    Json st = Json::object();
    st["breakages"] = breakages;
    st["first_breakage_time"] = first_break >= 0 ? Json(first_break) : Json();
    st["first_not_converged_time"] = first_nc >= 0 ? Json(first_nc) : Json();
    st["max_penetration"] = max_pen;
    st["gauss_seidel_iterations"] = total_iterations;
    st["mean_iterations_per_step"] =
        steps_done ? static_cast<double>(total_iterations) / static_cast<double>(steps_done) : 0.0;
    st["contact_sweeps"] = contact_sweeps;
    Json by = Json::object();
    for (int k = 0; k < 3; ++k)
      by[kEndings[k]] = {{"steps", endings[k].steps}, {"sweeps", endings[k].sweeps},
                         {"contact_sweeps", endings[k].contact_sweeps}};
    st["solves"] = by;
    st["newton"] = {{"steps", newton_steps}, {"converged", newton_converged},
                    {"iterations", newton_iterations}};
    st["pivoting"] = {{"steps", pivot_steps}, {"converged", pivot_converged}, {"pivots", pivots}};
    st["breakage_checks_skipped_unconverged"] = checks_skipped;
    st["grains"] = static_cast<long>(w.n());
    st["mass"] = w.mass();
    return st;
  }

  // Wall-clock measurements (with wall_seconds and started, the only fields that differ
  // between two runs of the same scene).
  Json timing(double wall_seconds) const {
    Json tm = Json::object();
    tm["solve_seconds"] = solve_seconds;
    tm["gs_ns_per_contact_sweep"] = contact_sweeps > 0 ? 1e9 * solve_seconds / contact_sweeps : 0.0;
    Json bys = Json::object();
    for (int k = 0; k < 3; ++k) bys[kEndings[k]] = endings[k].seconds;
    tm["newton_seconds"] = newton_seconds;
    tm["pivoting_seconds"] = pivot_seconds;
    tm["solve_seconds_by_ending"] = bys;
    // started beside the sweeps (a step that converges cancels it), and taken by Newton
    tm["cold_tries_ahead"] = {{"started", cold_started}, {"used", cold_used}};
    tm["lanes"] = isa_name(best_isa());  // the coloured sweep's widest (results do not depend on it)
    // The phases of a step in their order (stepper.cpp, simulation.cpp), the run's setup
    // before them and its output after; other: the rest of wall_seconds (the loop itself).
    Json ph = Json::object();
    ph["setup"] = setup_seconds;
    ph["detection"] = detect_seconds;
    ph["solve"] = solve_seconds;
    ph["integration"] = integrate_seconds;
    ph["stress"] = stress_seconds;
    ph["fragmentation"] = fragment_seconds;
    ph["output"] = output_seconds;
    ph["other"] = wall_seconds - (setup_seconds + detect_seconds + solve_seconds +
                                  integrate_seconds + stress_seconds + fragment_seconds +
                                  output_seconds);
    tm["phases_seconds"] = ph;
    return tm;
  }
};

void write_breakages(RunWriter& out, const StepRecord& rec, double t) {
  for (auto& b : rec.breakages) {
    std::string frags;
    for (size_t k = 0; k < b.fragments.size(); ++k)
      frags += (k ? " " : "") + std::to_string(b.fragments[k]);
    out.breakage().row({t, static_cast<long long>(b.id), b.x, b.y, b.radius, b.generation,
                        b.s1, b.s2, b.angle, frags});
  }
}

void write_history_row(RunWriter& out, const StepRecord& rec, const World& w, double t) {
  const SolveResult& sr = rec.info.solve;
  const bool pis = rec.has_piston;
  const double area = w.width * w.thickness;
  out.history().row({t, Cell::opt(pis, w.piston_y), Cell::opt(pis, rec.piston_force),
                     Cell::opt(pis, rec.piston_force / area), rec.floor_force,
                     rec.left_force, rec.right_force, Cell::opt(rec.rev.valid, rec.rev.sxx),
                     Cell::opt(rec.rev.valid, rec.rev.syy), Cell::opt(rec.rev.valid, rec.rev.sxy),
                     static_cast<long>(w.n()), rec.contacts, w.broken, w.mass(),
                     w.kinetic_energy(), sr.iterations, sr.residual, sr.change,
                     sr.converged ? 1 : 0, rec.info.penetration,
                     rec.info.newton_ran ? rec.info.newton.iterations : 0});
}

// snapshots/<stem>.grains.csv and .contacts.csv; returns run.json's entry for it.
Json write_snapshot(RunWriter& out, Simulation& sim, double requested, double t) {
  const World& w = sim.world();
  const std::string stem = snapshot_name(requested);
  CsvFile g(out.partial() + "/snapshots/" + stem + ".grains.csv", schema().grains_columns);
  for (size_t i = 0; i < w.n(); ++i)
    g.row({static_cast<long long>(w.id[i]), static_cast<long long>(w.parent[i]),
           w.generation[i], w.x[i], w.y[i], w.r[i], w.body[i].vx, w.body[i].vy,
           w.body[i].w, w.sxx[i], w.syy[i], w.sxy[i]});
  CsvFile c(out.partial() + "/snapshots/" + stem + ".contacts.csv", schema().contacts_columns);
  for (auto& r : sim.contact_rows())
    c.row({static_cast<long long>(r.i), static_cast<long long>(r.j), r.x, r.y, r.nx, r.ny,
           r.fn, r.ft});
  g.close();
  c.close();
  return {{"requested", requested}, {"time", t}, {"file", stem}};
}

// snapshot_times and k * snapshot_interval, k = 0..floor(duration/snapshot_interval), one
// per file name (%.6f), increasing (comparison/scene.py Scene.snapshot_schedule).
std::vector<double> snapshot_schedule(const Scene& sc) {
  std::vector<double> times;
  for (double v : sc.numbers("snapshot_times")) times.push_back(v);
  if (sc.has("snapshot_interval")) {
    const double iv = sc.num("snapshot_interval");
    std::set<std::string> stems;
    for (double t : times) stems.insert(snapshot_name(t));
    const long kmax = static_cast<long>(std::floor(sc.num("duration") / iv + 1e-9));
    for (long k = 0; k <= kmax; ++k)
      if (stems.insert(snapshot_name(k * iv)).second) times.push_back(k * iv);
  }
  std::sort(times.begin(), times.end());
  return times;
}

std::string at(long s, double t) {
  return "step " + std::to_string(s) + " (t = " + py_repr(t) + " s)";
}

}  // namespace

// The run: load and bound the scene, claim the output folder, step (counting, writing
// rows, breakages and snapshots as their times come), then run.json and the rename.
int run_command(const RunOptions& o) {
  Scene sc;
  try {
    sc = load_scene(o.scene, o.sets);
  } catch (const SceneError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  const auto wall0 = std::chrono::steady_clock::now();
  Parameters p = parameters_from_scene(sc);
  Simulation sim(world_from_scene(sc), p);
  sim.set_timing(true);
  const double dt = p.step.dt;
  const double duration = sc.num("duration");
  const double interval = sc.num("output_interval");
  // A step count the loop can reach: duration/dt is bounded (schema [rules] max_steps)
  // before it is converted, so an absurd duration or dt is bad input, not a run of one step.
  const double steps_wanted = std::ceil(duration / dt - 0.5);
  if (!(steps_wanted <= schema().max_steps)) {
    std::cerr << sc.path << ": [engine.reference] dt: expected at most "
              << py_repr(schema().max_steps) << " steps (duration/dt), got "
              << py_repr(steps_wanted) << "\n";
    return 2;
  }
  const long nsteps = std::max(1L, static_cast<long>(steps_wanted));
  // History rows k = 0..floor(duration/interval) (1e-9 guards 0.04/1e-4 = 399.999...).
  const long nrows = static_cast<long>(std::floor(duration / interval + 1e-9)) + 1;
  const std::vector<double> snaps = snapshot_schedule(sc);

  Json meta = run_head(sc, dt);
  const std::vector<std::string> extra = {"iterations", "residual", "change", "converged",
                                          "penetration", "newton"};
  catch_interrupts();
  std::optional<RunWriter> writer;
  try {
    writer.emplace(o.out, extra, meta);
  } catch (const OutRefused& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "dem2d: " << e.what() << "\n";
    return 1;
  }
  RunWriter& out = *writer;
  if (!o.dump_steps.empty()) std::filesystem::create_directories(o.dump_dir);
  Json warnings = sc.warnings;
  Json snapshots = Json::array();
  Tally tally;
  Progress progress(nsteps, duration);
  long next_row = 0, next_snap = 0, unstable = 0, infeasible = 0, steps_done = 0;
  std::string status = "ok", message;
  int signal_seen = 0;
  using Clock = std::chrono::steady_clock;
  auto seconds_since = [](Clock::time_point a) {
    return std::chrono::duration<double>(Clock::now() - a).count();
  };
  tally.setup_seconds = seconds_since(wall0);
  try {
    for (long s = 1; s <= nsteps; ++s) {
      if ((signal_seen = interrupt_signal())) {
        message = std::string("interrupted by ") + signal_name(signal_seen) + " after step " +
                  std::to_string(steps_done) + " of " + std::to_string(nsteps) + " (t = " +
                  py_repr(sim.time()) + " s)";
        break;
      }
      StepRecord rec;
      if (std::find(o.dump_steps.begin(), o.dump_steps.end(), s) != o.dump_steps.end())
        sim.stepper().set_dump(o.dump_dir + "/step" + std::to_string(s) + ".fc2d.dat");
      const bool finite = sim.advance(rec);
      steps_done = s;
      const double t = sim.time();
      if (!finite) {
        unstable = 1;
        status = "unstable";
        message = "NaN/Inf in the contact solve at step " + std::to_string(s) + " (t = " +
                  py_repr(t) + " s); the run stopped there";
        break;
      }
      tally.count(rec, t, sim.stepper().contacts().size());
      const auto to = Clock::now();
      write_breakages(out, rec, t);
      for (; next_row < nrows && step_for_time(next_row * interval, dt) <= s; ++next_row)
        write_history_row(out, rec, sim.world(), t);
      for (; next_snap < static_cast<long>(snaps.size()) &&
             step_for_time(snaps[next_snap], dt) <= s; ++next_snap)
        snapshots.push_back(write_snapshot(out, sim, snaps[next_snap], t));
      progress.tick(s, t, tally.breakages);
      tally.output_seconds += seconds_since(to);
      if (rec.info.certificate_ran && rec.info.certificate.infeasible) {
        infeasible = 1;
        status = "infeasible";
        message = at(s, t) + " has no solution: " + rec.info.certificate.summary +
                  "; the run stopped there, nothing broke on it";
        break;
      }
      if (!rec.info.solve.converged && p.stop_on_not_converged) {
        message = at(s, t) + " did not converge; the run stopped there (on_not_converged = \"stop\")";
        break;
      }
    }
    progress.finish(steps_done, sim.time(), tally.breakages);
    if (status == "ok" && tally.not_converged > 0) {
      status = "not_converged";
      if (message.empty())
        message = std::to_string(tally.not_converged) + " of " + std::to_string(steps_done) +
                  " steps did not converge (first at t = " + py_repr(tally.first_nc) +
                  " s); they are flagged converged = 0 in history.csv";
    }
    if (tally.tunnelled > 0)
      warnings.push_back(std::to_string(tally.tunnelled) +
                         " contacts appeared already overlapping (worst " +
                         fmt_g(tally.worst_tunnel, 3) + " m): pairs missed by the alert distance");
    meta["steps"] = steps_done;
    meta["simulated_time"] = sim.time();
    const double wall = seconds_since(wall0);
    meta["wall_seconds"] = wall;
    meta["status"] = status;
    meta["failed_steps"] = {{"not_converged", tally.not_converged}, {"unstable", unstable},
                            {"infeasible", infeasible}};
    meta["message"] = message;
    meta["warnings"] = warnings;
    meta["snapshots"] = snapshots;
    meta["stats"] = tally.stats(sim.world(), steps_done);
    meta["timing"] = tally.timing(wall);
    if (signal_seen || (signal_seen = interrupt_signal())) {
      if (message.empty() || status != "ok")
        message = std::string("interrupted by ") + signal_name(signal_seen) + " at the end; " + message;
      out.fail(meta, "interrupted", message);
      std::cerr << o.out << ": " << message << "; left in " << out.partial() << "\n";
      return 128 + signal_seen;
    }
    out.finish(meta);
  } catch (const std::exception& e) {
    meta["warnings"] = warnings;
    meta["snapshots"] = snapshots;
    const bool io = dynamic_cast<const IoError*>(&e) != nullptr;
    out.fail(meta, "failed", std::string(io ? "write failed: " : "exception: ") + e.what());
    std::cerr << "dem2d: " << (io ? "write failed: " : "") << e.what() << "; left in "
              << out.partial() << "\n";
    return 1;
  }
  return status == "ok" ? 0 : 3;
}

}  // namespace dem2d
