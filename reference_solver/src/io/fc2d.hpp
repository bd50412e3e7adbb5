// The local 2D frictional contact problem of one step, u = W r + q, r and u in [n, t]
// per contact, in Siconos's FrictionContactProblem text format (frictionContact_printInFile:
// dimension, contacts, the NumericsMatrix W, q, mu), and the residuals of an answer.
// tools/local_solve.hpp solves such files (`dem2d local-solve`).
#pragma once
#include <string>
#include <vector>

#include "contact_table.hpp"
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
// full precision; PATH.json beside it holds the pairs and the warm start (the impulses
// the stepper started from, scaled the same way).
void write_fc2d(const std::string& path, const World& w, const ContactTable& t, double w_ref);
Fc2dProblem read_fc2d(const std::string& path);  // dense, SBM or sparse (CSC/triplet) W

// Row a of u = W r + q.
void fc2d_row(const Fc2dProblem& p, const std::vector<double>& r, int a, double& un, double& ut);
// Shared residual with rho = 1: ||r - P_K(r - u^)|| / max(||q||, ||r||, ||u||).
double fc2d_residual(const Fc2dProblem& p, const std::vector<double>& r,
                     std::vector<double>* u_out = nullptr);
// dem2d's acceptance residual (contact_residual) in the file's terms, the twin of
// comparison/bench/fc2d.py dem2d_residual: max(||r - P_K(r - u^)||, ||min(u_n, 0)||) /
// max(||q||, ||W r||, ||u||). A self-stress of any size cannot make it small while a
// contact still closes; the shared residual, with ||r|| in its scale, can (a jam's
// impulses grow without bound and it falls as 1/||r||).
double fc2d_w_residual(const Fc2dProblem& p, const std::vector<double>& r);
}  // namespace dem2d
