// Nonlinear Gauss-Seidel over the contact table: each contact in turn solves its local
// frictional problem with the bipotential predictor-corrector (one or more local steps,
// u updated through the local Delassus block), then pushes its impulse increment into
// the two bodies so that the next contact sees it (Jean & Moreau 1992). With
// SolveOptions::anderson > 0 the sweeps are Anderson-accelerated (anderson.hpp).
#pragma once
#include <functional>
#include <vector>

#include "contact_kernel.hpp"
#include "contact_table.hpp"
#include "world.hpp"

namespace dem2d {

// Sequential: the contact table in order (the paper's Gauss-Seidel); Coloured: colour
// after colour (contact_view.hpp), vectorised and threaded, the same fixed point.
enum class SolveOrder { Sequential, Coloured };

struct SolveOptions {
  double tolerance = 1e-6;
  int max_iterations = 2000;
  int local_iterations = 1;
  double rho = 1.0;        // residual scale: impulses are measured as rho^-1 r (velocity units)
  double qnorm = 0.0;      // ||q|| of the step's local problem (velocity units, no shift)
  const double* qn = nullptr;  // free local velocities (shift included), one per contact
  const double* qt = nullptr;
  const double* wn = nullptr;  // local Delassus diagonal, for local_iterations > 1
  const double* wt = nullptr;
  bool fixed_sweeps = false;  // benchmark: run exactly max_iterations sweeps, no checks
  int anderson = 0;  // Anderson memory (anderson.hpp); 0: plain Gauss-Seidel
  int jam_window = 50;  // sweeps; 0: only the cap ends a failing solve
  // Sweeps between plateau checks (0: off): once the best residual over the last 8 checks
  // is no better than 0.8 x the best over the 8 before, the sweeps go on with the normal
  // shift mu |u_t| frozen and updated every 40 sweeps (bipotential_step_s): Gauss-Seidel
  // with the live coupling can circle a fixed point it does not reach (oedometer32 under
  // the press, a 150-contact step: residual 9e-4 after 20 000 sweeps; frozen, 1e-4 in
  // about 600, as Siconos's Lemke's exact answer confirms).
  int plateau_window = 0;
  bool trace = false;  // print the measured sweeps to stderr (DEM2D_TRACE=1, debugging)
  SolveOrder order = SolveOrder::Sequential;
  Isa isa = Isa::Scalar;       // the coloured order's lanes
  ThreadTeam* team = nullptr;  // the coloured order's threads (null: this one)
  // Called once after this many sweeps if the solve goes on (0: never): the stepper then
  // starts the Newton stage's cold try beside the remaining sweeps (newton_speculation.hpp).
  int slow_after = 0;
  std::function<void()> on_slow;
};

// What the change measure needs from the bodies: masses (0 for walls) and the free
// velocities (those before any impulse), so that ||r||_W^2 = sum m |v - v_free|^2.
struct BodyMetric {
  std::vector<double> mx, my, mI;
  std::vector<Body> free;
};

struct SolveResult {
  int iterations = 0;
  // Relative change of the impulses over the last sweep in the norm of W,
  // ||dr||_W / ||r||_W with ||r||_W^2 = r.W r = sum_b m_b |dv_b|^2: the impulse change
  // as the bodies feel it. (The raw ||dr|| / ||r|| never settles in a hyperstatic
  // packing, where W is singular and Gauss-Seidel drifts along self-equilibrated
  // impulse fields that change nothing.)
  double change = 0;
  double residual = 0;   // contact_residual() below, at the state returned
  bool converged = false;
  bool finite = true;
  double impulse_half = 0, impulse_end = 0;  // ||r|| at half the cap and at the end
  bool jammed = false;  // stopped early: residual stagnating while ||r|| keeps growing
  bool frozen = false;  // went on with frozen shifts after a plateau
};

// One sweep; with `sums`, returns sum |dr|^2 and sum |r|^2 through the references.
// s: the frozen normal shifts mu |u_t| per contact (bipotential_step_s), or null: live.
void gs_sweep(std::vector<Contact>& c, Body* b, int local_iterations, const double* wn,
              const double* wt, double& d2, double& r2, bool sums = true,
              const double* s = nullptr);

// The normalised residual of the local problem at the current impulses and velocities:
//   ||r - P_K(r - rho u^)|| / rho  /  max(||q||, ||W r||, ||u||),   rho = 1 / w_ref,
// impulses measured in velocity units. It is the residual of Siconos's fc2d solvers with
// ||r|| replaced by ||W r|| = ||u - q||, the velocity the impulses produce: a self-stress
// (W d = 0: forces that cancel on every grain) then cannot make a violated constraint
// look small. In a jam the impulses grow without bound along such a d, and with ||r|| in
// the scale a step with the piston still penetrating at its full speed would pass as
// converged. The scale also leaves out the gap shift, which is not a body velocity
// (qnorm must be computed the same way). q: the free local velocities, shift included.
// The result is the larger of that and ||min(u_n, 0)|| / scale, the contacts still
// closing: a solution has none, and once the impulses are 1e16 times rho u^ (an
// extrapolation run away on an infeasible problem) r - rho u^ rounds to r and the
// first term reads zero while the piston still penetrates at full speed. (An opening
// contact under such an impulse would still read zero: out of reach, plain sweeps get to
// r / (rho u) ~ 4e6 after 1e5 sweeps on a jam, and Anderson's steps are bounded.)
double contact_residual(const std::vector<Contact>& c, const Body* b, double rho, double qnorm,
                        const double* qn, const double* qt);

SolveResult gauss_seidel(std::vector<Contact>& c, Body* b, std::size_t nbodies,
                         const BodyMetric& metric, const SolveOptions& o);

}  // namespace dem2d
