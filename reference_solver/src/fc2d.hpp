// The local 2D frictional contact problem of one step, u = W r + q, r and u in [n, t]
// per contact, in Siconos's FrictionContactProblem text format (frictionContact_printInFile:
// dimension, contacts, the NumericsMatrix W, q, mu), and a Gauss-Seidel/bipotential solver
// for such files (`dem2d local-solve`).
#pragma once
#include <string>
#include <vector>

#include "contact_table.hpp"
#include "newton_options.hpp"
#include "world.hpp"

namespace dem2d {

// Sparse block form of W: for each contact a, the 2x2 blocks W_ab (row-major nn nt tn tt).
struct Fc2dProblem {
  int contacts = 0;
  std::vector<double> q, mu;              // 2 per contact / 1 per contact
  std::vector<std::vector<int>> cols;     // per row block a: column blocks b
  std::vector<std::vector<double>> vals;  // per row block a: 4 values per column block
  std::vector<double> diag(int a) const;  // W_aa
};

// Writes the step's problem (impulses scaled by w_ref: W/w_ref, q) in the SBM storage,
// full precision. `r0` are the impulses the stepper started from (scaled the same way).
void write_fc2d(const std::string& path, const World& w, const ContactTable& t, double w_ref);
Fc2dProblem read_fc2d(const std::string& path);  // dense, SBM or sparse (CSC/triplet) W

struct LocalSolveOptions {
  double tolerance = 1e-6;
  int max_iterations = 10000;
  double gamma = 0.5;
  int local_iterations = 1;
  int anderson = 0;  // Anderson memory (anderson.hpp), as engine.reference.anderson_memory
  bool newton = false;       // semismooth Newton (fc2d_newton.hpp) if Gauss-Seidel does not converge
  bool newton_only = false;  // Newton from r = 0, no Gauss-Seidel
  bool lemke = false;        // then lexicographic Lemke (pivoting.hpp) if still unconverged
  NewtonKnobs newton_knobs;  // its tolerance is `tolerance`
};
struct LocalSolveResult {
  int iterations = 0;
  double residual = 0, change = 0, seconds = 0;
  double w_residual = 0;  // fc2d_w_residual at the end (computed with newton / newton_only)
  bool converged = false, finite = true;
  NewtonResult newton;  // iterations 0 when Newton did not run
  int lemke_pivots = -1;  // -1 when Lemke did not run
  bool lemke_solved = false;
  std::vector<double> r, u;
};
// Shared residual with rho = 1: ||r - P_K(r - u^)|| / max(||q||, ||r||, ||u||).
double fc2d_residual(const Fc2dProblem& p, const std::vector<double>& r,
                     std::vector<double>* u_out = nullptr);
// dem2d's acceptance residual (contact_residual) in the file's terms, the twin of
// comparison/bench/fc2d.py dem2d_residual: max(||r - P_K(r - u^)||, ||min(u_n, 0)||) /
// max(||q||, ||W r||, ||u||). A self-stress of any size cannot make it small while a
// contact still closes; the shared residual, with ||r|| in its scale, can (a jam's
// impulses grow without bound and it falls as 1/||r||).
double fc2d_w_residual(const Fc2dProblem& p, const std::vector<double>& r);
// With newton, newton_only or lemke, converged means both residuals <= tolerance.
LocalSolveResult local_solve(const Fc2dProblem& p, const LocalSolveOptions& o);

int local_solve_command(const std::vector<std::string>& args);

}  // namespace dem2d
