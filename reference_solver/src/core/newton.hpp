// The second stage of a step's contact solve: semismooth Newton (newton_core.hpp) on the
// contact table, for the steps Gauss-Seidel leaves unconverged. Same problem as
// gauss_seidel(): u = W r + q, W = H M^-1 H^T from the table and the bodies' inverse
// masses, q = the free local velocities with the gap shift (SolveOptions::qn, qt).
// Callable right after gauss_seidel() returns, with the same arguments: it starts from
// the table's impulses and leaves the table's rn, rt and the body velocities consistent,
// v = v_free + M^-1 H^T r (BodyMetric::free), as after a sweep. Converged means
// contact_residual() <= tolerance, the test Gauss-Seidel uses.
#pragma once
#include <vector>

#include "contact_table.hpp"
#include "gauss_seidel.hpp"
#include "newton_core.hpp"
#include "world.hpp"

namespace dem2d {

struct NewtonOptions : NewtonKnobs {
  double rho = 1.0;            // residual scale, as SolveOptions::rho (1 / w_ref)
  double qnorm = 0.0;          // as SolveOptions::qnorm
  const double* qn = nullptr;  // free local velocities, shift included, one per contact
  const double* qt = nullptr;
  const double* wn = nullptr;  // local Delassus diagonal (for the fallback sweeps)
  const double* wt = nullptr;
  int local_iterations = 1;    // of the fallback sweeps, as SolveOptions::local_iterations
};

// The problem's fields of the options Gauss-Seidel ran with (tolerance included), the
// knobs at their defaults: newton_solve(cs, b, nb, metric_, newton_options(o)).
NewtonOptions newton_options(const SolveOptions& o);

// `cold`: the cold try, if it ran beside Gauss-Seidel (newton_speculation.hpp).
NewtonResult newton_solve(std::vector<Contact>& c, Body* b, std::size_t nbodies,
                          const BodyMetric& metric, const NewtonOptions& o,
                          const ColdTryFn& cold = nullptr);

// The table's problem for newton_iterate: the system, and the residual and the fallback
// sweeps on the table and the bodies (which they overwrite: velocities v_free + M^-1 H^T r).
struct TableProblem {
  TableProblem(std::vector<Contact>& c, Body* b, std::size_t nbodies, const BodyMetric& metric,
               const NewtonOptions& o);
  FcSystem s;
  ResidualFn residual;
  SweepFn sweeps;
};

// The table's problem u = W r + q (o.qn, o.qt; mu per contact), W times `scale`: with
// scale = rho, the solve's scale, whose impulses are the table's divided by rho.
FcSystem table_system(const std::vector<Contact>& c, const Body* b, std::size_t nbodies,
                      const NewtonOptions& o, double scale = 1.0);
// The table's impulses (rn, rt per contact) divided by `scale`.
std::vector<double> table_impulses(const std::vector<Contact>& c, double scale = 1.0);

// Sets the table's impulses to r and the velocities to v_free + M^-1 H^T r, afresh.
void apply_impulses(std::vector<Contact>& c, Body* b, std::size_t nbodies,
                    const BodyMetric& metric, const std::vector<double>& r);

}  // namespace dem2d
