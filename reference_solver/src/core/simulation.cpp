#include "simulation.hpp"

#include <chrono>
#include <cmath>

namespace dem2d {

Parameters parameters_from_scene(const Scene& s) {
  Parameters p;
  StepParams& st = p.step;
  st.dt = s.num("engine.reference.dt");
  st.theta = s.num("engine.reference.theta");
  st.tolerance = s.num("engine.reference.tolerance");
  st.max_iterations = static_cast<int>(s.integer("engine.reference.max_iterations"));
  st.gamma = s.num("engine.reference.gamma");
  st.local_iterations = static_cast<int>(s.integer("engine.reference.local_iterations"));
  st.alert = s.num("engine.reference.alert");
  st.jam_window = static_cast<int>(s.integer("engine.reference.jam_window"));
  st.anderson = static_cast<int>(s.integer("engine.reference.anderson_memory"));
  st.order = s.str("engine.reference.solve_order") == "coloured" ? SolveOrder::Coloured
                                                                  : SolveOrder::Sequential;
  st.threads = static_cast<int>(s.integer("engine.reference.threads"));
  st.newton_iterations = static_cast<int>(s.integer("engine.reference.newton_iterations"));
  st.pivot_contacts = static_cast<int>(s.integer("engine.reference.pivot_contacts"));
  st.cold_try_after = static_cast<int>(s.integer("engine.reference.cold_try_after"));
  p.stress_window = s.num("stress_window");
  p.stop_on_not_converged = s.str("engine.reference.on_not_converged") == "stop";
  if (s.has_table("fragmentation") && s.flag("fragmentation.enabled")) {
    p.frag.enabled = true;
    p.frag.sigma_t = s.num("material.tensile_strength");
    p.frag.sigma_c = s.num("material.compressive_strength");
    p.frag.max_generation =
        s.has("fragmentation.max_generation")
            ? static_cast<int>(s.integer("fragmentation.max_generation")) : 0;
    p.frag.min_radius = s.num("fragmentation.min_radius");
    p.frag.conserve_mass = s.str("fragmentation.mass") == "conserve";
    p.frag.pattern = schema().patterns.at(s.str("fragmentation.pattern"));
    p.check_interval = static_cast<int>(s.integer("fragmentation.check_interval"));
  }
  if (s.has("rev.band")) {
    p.has_rev = true;
    const auto band = s.numbers("rev.band");
    p.rev_lo = band[0];
    p.rev_hi = band[1];
  }
  return p;
}

World world_from_scene(const Scene& s) {
  World w;
  w.width = s.num("box.width");
  w.thickness = s.num("thickness");
  const auto g = s.numbers("gravity");
  w.gx = g[0];
  w.gy = g[1];
  w.mu = s.num("material.friction");
  w.wall_mu = s.has("material.wall_friction") ? s.num("material.wall_friction") : w.mu;
  if (s.has_table("piston")) {
    w.has_piston = true;
    w.piston_y = s.num("piston.y0");
    const std::string& control = s.str("piston.control");
    w.pressure_piston = control == "pressure";
    w.press = control == "press";
    if (w.pressure_piston) {
      w.piston_mass = s.num("piston.mass");
      w.pressure0 = s.num("piston.pressure0");
      w.pressure_rate = s.num("piston.pressure_rate");
    } else {
      w.piston_speed = s.num("piston.velocity");
    }
    if (w.press) {
      w.piston_mass = s.num("piston.mass");
      w.press_stiffness = s.num("piston.stiffness");
      w.crosshead_y0 = w.piston_y;
    }
  }
  const double rho = s.num("material.density");
  for (std::size_t k = 0; k < s.radius.size(); ++k)
    w.add_grain(static_cast<std::int64_t>(k), -1, 0, s.x[k], s.y[k], s.radius[k], rho, 0, 0, 0);
  w.finish_bodies();
  // The press closes on the sample: its piston starts at rest on the top grain, the
  // crosshead moves from t = 0 and the spring loads it as k v t (no impact).
  return w;
}

bool Simulation::advance(StepRecord& rec) {
  const double h = p_.step.dt;
  rec = StepRecord();
  rec.info = stepper_.step(time(), timing_);
  ++step_;
  if (!rec.info.solve.finite) return false;
  const auto t0 = timing_ ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point();
  const std::size_t n = world_.n();
  const ContactTable& t = stepper_.contacts();
  rec.has_piston = world_.has_piston;
  std::array<double, kWalls> wall{};
  for (const Contact& c : t.c) {
    if (c.rn > 0) ++rec.contacts;
    if (static_cast<std::size_t>(c.j) >= n) wall[c.j - static_cast<int>(n)] += c.rn / h;
  }
  grain_moment_sums(world_, t, h, p_.step.theta, stepper_.w_begin(), sums_);
  // Stresses and wall forces as window means (stress_window.hpp): what the criterion
  // reads and history.csv reports.
  window_.push(world_.id, sums_, wall);
  rec.floor_force = window_.mean_wall_force(kFloor);
  rec.left_force = window_.mean_wall_force(kLeft);
  rec.right_force = window_.mean_wall_force(kRight);
  rec.piston_force = window_.mean_wall_force(kPiston);
  grain_stresses(world_, window_.mean_sums());
  ids_at_solve_ = world_.id;
  if (p_.has_rev) rec.rev = rev_stress(world_, window_.mean_sums(), p_.rev_lo, p_.rev_hi);
  const auto t1 = timing_ ? std::chrono::steady_clock::now() : t0;
  rec.t_stress = std::chrono::duration<double>(t1 - t0).count();
  // No grain breaks on an unconverged solve: its impulses depend on where the solver
  // stopped, not on the physics.
  if (p_.frag.enabled && step_ % p_.check_interval == 0) {
    if (rec.info.solve.converged) {
      rec.breakages = fragment(world_, p_.frag);
      if (!rec.breakages.empty()) window_.follow(world_.id);
    } else {
      rec.check_skipped = true;
    }
  }
  if (timing_)
    rec.t_fragment = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  return true;
}

std::vector<ContactRow> Simulation::contact_rows() const {
  std::vector<ContactRow> rows;
  const ContactTable& t = stepper_.contacts();
  const double h = p_.step.dt;
  for (std::size_t a = 0; a < t.size(); ++a) {
    const Contact& c = t.c[a];
    if (!(c.rn > 0)) continue;
    const std::uint64_t lo = t.key[a] & 0xffffffffu;
    const std::int64_t i = static_cast<std::int64_t>(t.key[a] >> 32);
    const std::int64_t j = lo >= 0xfffffff0u ? wall_id(static_cast<int>(lo - 0xfffffff0u))
                                             : static_cast<std::int64_t>(lo);
    rows.push_back({i, j, t.px[a], t.py[a], c.nx, c.ny, c.rn / h, c.rt / h});
  }
  return rows;
}

}  // namespace dem2d
