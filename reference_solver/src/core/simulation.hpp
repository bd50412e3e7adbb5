// A scene in motion: the world, the stepper, stresses and fragmentation, step by step.
// The run command (run.cpp), the packing generator and the tests all drive this.
#pragma once
#include <string>
#include <vector>

#include "fragmentation.hpp"
#include "scene.hpp"
#include "stepper.hpp"
#include "stress.hpp"
#include "stress_window.hpp"
#include "world.hpp"

namespace dem2d {

struct ContactRow {  // one contact of a snapshot, by ids (walls negative)
  std::int64_t i, j;
  double x, y, nx, ny, fn, ft;
};

struct StepRecord {
  StepInfo info;
  std::vector<Breakage> breakages;
  bool has_piston = false;
  double piston_force = 0, floor_force = 0, left_force = 0, right_force = 0;
  long contacts = 0;  // contacts carrying a normal force
  RevStress rev;      // window means (stress_window) up to this step's solve, before its breakages
  bool check_skipped = false;  // the criterion was due but the solve did not converge
  double t_stress = 0, t_fragment = 0;  // seconds (only when timing is on)
};

struct Parameters {
  StepParams step;
  FragmentationParams frag;
  double stress_window = 0;  // s; 0: the step's own stress and forces
  int check_interval = 1;
  bool stop_on_not_converged = false;
  bool has_rev = false;
  double rev_lo = 0, rev_hi = 1;
};

Parameters parameters_from_scene(const Scene& s);
World world_from_scene(const Scene& s);

class Simulation {
 public:
  Simulation(World w, const Parameters& p)
      : world_(std::move(w)), p_(p), stepper_(world_, p.step),
        window_(StressWindow::steps_for(p.stress_window, p.step.dt)) {}
  // One step from step_ * dt; fills `rec`. Returns false when the solve was not finite.
  bool advance(StepRecord& rec);
  // Contacts of the last solve carrying a normal force, as snapshot rows.
  std::vector<ContactRow> contact_rows() const;
  long steps() const { return step_; }
  double time() const { return static_cast<double>(step_) * p_.step.dt; }
  World& world() { return world_; }
  const World& world() const { return world_; }
  Stepper& stepper() { return stepper_; }
  const Parameters& params() const { return p_; }
  // V_p sigma_p of the last solve, indexed like the grains before that step's breakages.
  const std::vector<Tensor2>& moment_sums() const { return sums_; }
  const StressWindow& window() const { return window_; }
  void set_timing(bool on) { timing_ = on; }  // per-step solve timing (two clock reads)

 private:
  World world_;
  Parameters p_;
  Stepper stepper_;
  StressWindow window_;
  long step_ = 0;
  bool timing_ = false;
  std::vector<Tensor2> sums_;
  std::vector<std::int64_t> ids_at_solve_;
};

}  // namespace dem2d
