// Semismooth Newton (newton_core.hpp) on a dumped problem (fc2d.hpp): W and q as read,
// the larger of the shared residual fc2d_residual() and fc2d_w_residual() as the
// acceptance test, plain bipotential sweeps
// (gamma / W_aa,nn, as local_solve) as the fallback. `dem2d local-solve --newton`.
#pragma once
#include <vector>

#include "fc2d.hpp"
#include "newton_core.hpp"

namespace dem2d {

FcSystem fc_system(const Fc2dProblem& p);

// One Gauss-Seidel sweep with the bipotential corrector, step gamma / W_aa,nn.
void fc_sweep(const Fc2dProblem& p, std::vector<double>& r, double gamma);

// Newton from r (2 per contact: zeros for a cold start, or a Gauss-Seidel iterate).
NewtonResult fc2d_newton(const Fc2dProblem& p, std::vector<double>& r, const NewtonKnobs& k,
                         double gs_gamma = 0.5);

}  // namespace dem2d
