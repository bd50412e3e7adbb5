// Semismooth Newton on the natural map of a 2D frictional contact problem u = W r + q
// (natural_map.hpp), the second stage after Gauss-Seidel (Qi & Sun 1993; Alart & Curnier
// 1991; the same scheme as Siconos's fc3d nonsmooth Newton, with a proximal term in place
// of its hybrid strategies). One iteration:
//  1. linearise Phi at r: per contact the regime of z = r - rho u^ and the blocks A, B;
//  2. separated contacts (A = I, B = 0) take d_a = -r_a; the others solve the reduced
//     system (A + B (W + eps Delta))_AA d_A = -Phi_A - (B W)_AS d_S with sparse LU
//     (SuiteSparse KLU through Eigen), Delta = diag(W_nn) per contact so that eps is relative.
//     In a hyperstatic packing W is singular (self-stresses, W d = 0) and so is J on the
//     sticking contacts; the proximal term makes the system regular and picks the step
//     with the least change along those directions (regularised Newton for non-isolated
//     solutions: Li, Fukushima, Qi & Yamashita 2004). eps is adapted as a trust region's
//     radius from the line search's outcome, down to reg_min: near a solution the step is
//     Newton's, far from it a damped one;
//  3. nonmonotone Armijo backtracking on the merit 1/2 sum_a |Phi_a / rho_a|^2 (velocity
//     units; along the Newton direction its derivative is -2 merit); a full step that
//     would return to the previous iterate (a 2-cycle across a kink) starts at half;
//  4. when no step length is accepted, a few Gauss-Seidel sweeps (the caller's) move r
//     and eps grows; Newton resumes from there.
// Convergence is the caller's residual (contact_residual for the stepper, the file's
// residuals for local-solve) <= tolerance at an iterate. It stops at max_iterations, or
// when the best residual has not halved over stall_window iterations (a jam: measured,
// the residual stays near 0.1 while the impulses grow). From a warm start it runs in two
// tries: warm for warm_iterations, then once cold from r = 0; the best iterate by that
// residual over both is returned. Deterministic: fixed orders; the cold try reads nothing
// of the warm one, so running it on another thread changes no bit.
#pragma once
#include <Eigen/SparseCore>
#include <atomic>
#include <functional>
#include <vector>

#include "newton_options.hpp"

namespace dem2d {

struct FcSystem {
  using Rows = Eigen::SparseMatrix<double, Eigen::RowMajor>;
  Rows W;                 // 2m x 2m, per contact [n, t]
  std::vector<double> q;                            // 2 per contact
  std::vector<double> mu;                           // 1 per contact
};

// The caller's acceptance residual at r, and `n` of its Gauss-Seidel sweeps from r (in place).
using ResidualFn = std::function<double(const std::vector<double>& r)>;
using SweepFn = std::function<void(std::vector<double>& r, int n)>;

// One try: iterations first..last from r, up to convergence, a non-finite iterate or a
// stall (stall_window). Between iterations it stops when `cancel` is set (cancelled: not
// to be used).
struct NewtonTry {
  std::vector<double> r, best;  // the last iterate; the first of the smallest residual
  double rres = 0, best_res = 0;
  int last_iteration = 0;       // first - 1 if none ran
  bool finite = true;           // the start (check_start) was finite
  bool broke = false, stalled = false, cancelled = false;
  NewtonResult counts;          // factorizations, line-search failures, sweeps, cycles
};
NewtonTry newton_try(const FcSystem& s, std::vector<double> r, const NewtonKnobs& k, int first,
                     int last, bool check_start, const ResidualFn& residual,
                     const SweepFn& sweeps, const std::atomic<bool>* cancel = nullptr);

// From a warm start (r not zero) with restart_cold, a cold try from r = 0 follows the warm
// one if that ends unconverged at iteration cold_try_first(k) - 1. It does not depend on
// the warm try: the stepper may run it beside Gauss-Seidel (newton_speculation.hpp).
int cold_try_first(const NewtonKnobs& k);
// The cold try from iteration `first`, if one was run beside: else r empty (run here).
using ColdTryFn = std::function<NewtonTry(int first)>;

// Starts from r (warm: a Gauss-Seidel iterate, or zeros) and returns the best iterate in r:
// the warm try, then the cold one if it follows, as one run (the best iterate over both).
NewtonResult newton_iterate(const FcSystem& s, std::vector<double>& r, const NewtonKnobs& k,
                            const ResidualFn& residual, const SweepFn& sweeps,
                            const ColdTryFn& cold = nullptr);

}  // namespace dem2d
