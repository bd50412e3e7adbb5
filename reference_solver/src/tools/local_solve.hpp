// `dem2d local-solve PROBLEM.dat`: a dumped step's problem (fc2d.hpp) solved as the
// stepper would (Gauss-Seidel with the bipotential, then optionally Newton and Lemke), to
// compare solvers on one step and with Siconos on the same file.
#pragma once
#include <string>
#include <vector>

#include "fc2d.hpp"
#include "newton_options.hpp"

namespace dem2d {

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
// With newton, newton_only or lemke, converged means both residuals <= tolerance.
LocalSolveResult local_solve(const Fc2dProblem& p, const LocalSolveOptions& o);

int local_solve_command(const std::vector<std::string>& args);

}  // namespace dem2d
