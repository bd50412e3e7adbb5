// The knobs and the outcome of the semismooth Newton stage (newton_core.hpp), apart so
// that option structs can carry them without pulling in Eigen. The defaults were measured
// on 19 dumped oedometer32 steps that Gauss-Seidel leaves unconverged (see the README of
// reference_solver).
#pragma once

namespace dem2d {

struct NewtonKnobs {
  double tolerance = 1e-6;
  int max_iterations = 150;
  double gamma = 1.0;          // rho_a = gamma / W_nn,a in the natural map
  double reg_factor = 1e-2;    // first eps = clamp(reg_factor * residual, reg_min, reg_max)
  double reg_min = 1e-10, reg_max = 1.0;
  int line_search_steps = 20;  // step halvings before the fallback
  double armijo = 1e-4;        // merit(t) <= max(last merits) - 2 armijo t merit
  int nonmonotone = 5;         // how many merits before the last one the reference spans
  int fallback_sweeps = 10;    // Gauss-Seidel sweeps after a failed line search
  int stall_window = 0;        // stop when the best residual has not halved in this many (0: off);
                               // 20 and 60 stopped oedometer32 steps (press) that converge in 72, 133
  bool restart_cold = true;    // from a warm start, once: restart from r = 0 on a stall or
  int warm_iterations = 20;    // after this many iterations without convergence
};

struct NewtonResult {
  bool converged = false, finite = true, stalled = false;
  int iterations = 0, factorizations = 0, line_search_failures = 0, fallback_sweeps = 0;
  int cycles = 0;    // 2-cycles broken by a half step
  int restarts = 0;  // cold restarts after a stall
  double residual = 0, seconds = 0;
};

}  // namespace dem2d
