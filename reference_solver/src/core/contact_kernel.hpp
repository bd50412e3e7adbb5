// The Gauss-Seidel sweep over a ContactView: each colour's contacts 8 or 4 at a time
// (AVX-512 or AVX2 when the processor has it, else the same arithmetic lane by lane),
// split between threads,
// then the overflow one by one. Per contact, the bipotential predictor-corrector with
// `local_iterations` steps on its local Delassus block, then the impulse increment pushed
// into its bodies (Jean & Moreau 1992, as gauss_seidel.cpp's sequential sweep).
//
// One result for every choice: the AVX-512, AVX2 and scalar lanes perform the same IEEE
// operations in the same order (no FMA), contacts of a colour share no body they write,
// and the convergence sums are added per group of 4 slots and then in slot order, so
// the impulses and the sums do not depend on the instruction set or the thread count.
// (The local iterations always run `local_iterations` steps: once a step leaves r
// unchanged the next ones do too, so this equals stopping at the fixed point.)
#pragma once
#include <vector>

#include "contact_view.hpp"

namespace dem2d {

// Ordered by width: a cap on the lanes is a minimum of two values.
enum class Isa { Scalar, Avx2, Avx512 };
Isa best_isa();               // the widest lanes this processor has
const char* isa_name(Isa i);

class ThreadTeam;             // parallel.hpp

struct SweepSums {
  double d2 = 0, r2 = 0;      // sum |dr|^2 and sum |r|^2 over the sweep
};

// One sweep; sums (when asked) in `out`. `team` null or of size 1: this thread only.
// frozen: the normal shift is the slots' sfix instead of mu |u_t| (bipotential_step_s).
void sweep_view(ContactView& v, bool sums, SweepSums& out, Isa isa, ThreadTeam* team,
                bool frozen = false);
// sfix = mu |u_t| of every slot at the current velocities.
void freeze_view(ContactView& v);

// Residual of the view's current state, as contact_residual() (gauss_seidel.hpp); with
// AVX2 the terms 4 slots at a time, each sum added slot by slot in slot order: the same bits.
double view_residual(const ContactView& v, double rho, double qnorm, Isa isa = Isa::Scalar);

}  // namespace dem2d
