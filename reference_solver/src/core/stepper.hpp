// One Moreau-Jean time step of the rigid discs (see stepper.cpp for the order).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "certificate.hpp"
#include "contact_table.hpp"
#include "gauss_seidel.hpp"
#include "newton_options.hpp"
#include "grid.hpp"
#include "parallel.hpp"
#include "pivoting.hpp"
#include "world.hpp"

namespace dem2d {

struct StepParams {
  double dt = 1e-5;
  double theta = 0.5;
  double tolerance = 1e-6;
  int max_iterations = 2000;
  double gamma = 0.5;         // relative to 1 / W_nn of each contact's block
  int local_iterations = 1;
  double alert = 0.05;        // activation distance, fraction of the smaller radius
  bool fixed_sweeps = false;  // benchmark mode
  int jam_window = 50;  // sweeps between jam checks (0: off)
  int anderson = 0;     // Anderson memory of the sweeps (0: plain Gauss-Seidel)
  SolveOrder order = SolveOrder::Sequential;
  int threads = 1;      // coloured order: threads (0: as many as pay, see stepper.cpp)
  int newton_iterations = 0;  // the second stage's cap (0: Gauss-Seidel only)
  int pivot_contacts = 0;     // the third stage (Lemke) up to this many contacts (0: off)
  int cold_try_after = 0;     // sweeps after which Newton's cold try starts ahead (0: off)
  Isa max_isa = Isa::Avx512;  // coloured order: the widest lanes (the processor's at most)
};

struct StepInfo {
  SolveResult solve;          // converged: by Gauss-Seidel, the Newton or the pivoting stage
  bool gs_converged = false;  // Gauss-Seidel alone converged
  bool newton_ran = false;
  NewtonResult newton;
  bool pivot_ran = false;
  PivotResult pivot;
  bool certificate_ran = false;
  Certificate certificate;    // infeasible: no solution exists (a proof), see certificate.hpp
  DetectStats detect;
  double penetration = 0;  // largest overlap at the end of the step, m
  double qnorm = 0;
  // seconds (only when timing is on): 1, 2-4 (the Newton stage among them), 5-6
  double t_detect = 0, t_solve = 0, t_newton = 0, t_integrate = 0;
  // Newton's cold try run ahead on a second thread (newton_speculation.hpp): started, and
  // taken by the Newton stage (timing only: the results are the same either way).
  bool cold_ahead_started = false, cold_ahead_used = false;
};

class ColdTryAhead;

class Stepper {
 public:
  Stepper(World& w, const StepParams& p);
  ~Stepper();
  // Advances from t to t + dt; returns what the solve did. Positions stay unchanged when
  // the solve produced NaN/Inf (info.solve.finite == false).
  StepInfo step(double t, bool timing = false);
  const ContactTable& contacts() const { return table_; }
  ContactTable& contacts() { return table_; }
  const StepParams& params() const { return p_; }
  void set_params(const StepParams& p) { p_ = p; }
  // Velocities at the beginning of the last step (grains, then the piston), for eq. (4).
  const std::vector<double>& w_begin() const { return w0_; }
  // Writes the local problem of the next step to `path` (Siconos fc2d text format).
  void set_dump(const std::string& path) { dump_path_ = path; }

 private:
  // The stages of step(), in its order (stepper.cpp).
  void stiffen_press();
  void detect(StepInfo& info);
  void free_velocities(double t);
  void local_velocities(StepInfo& info);
  void solve(StepInfo& info);
  void integrate();
  double penetration() const;

  World& w_;
  StepParams p_;
  ContactTable table_, old_;
  CellGrid grid_;
  std::vector<double> vx0_, vy0_, w0_;
  BodyMetric metric_;
  double wref_ = 1.0;  // mean W_nn of this step's contacts: the solve's impulse scale
  std::string dump_path_;
  std::unique_ptr<ThreadTeam> team_;
  std::unique_ptr<ColdTryAhead> ahead_;  // Newton's cold try beside the sweeps (4 b)
};

}  // namespace dem2d
