// Grain stress, the paper's eq. (4) (Love-Weber with the rigid-body inertia term):
//   V_p sigma_p = sum_a b_a (x) f_a  -  int_p rho x (x) x'' dV,
// b the branch vector centre -> contact point, f = r/h the mean contact force on the
// grain over the step, x'' = a + alpha z^x - omega^2 x about the centre. With
// int rho x (x) x dV = (I/2) 1, the inertia term is  -alpha (I/2) [[0,1],[-1,0]] +
// omega^2 (I/2) 1: it cancels the antisymmetric part of the first sum (the torque
// I alpha), so sigma_p is symmetric to round-off; gravity acts at the centre and drops
// out. V_p = pi r^2 T; tension positive.
// REV stress, eq. (5): sigma = (1/V) sum_{p in REV} V_p sigma_p.
#pragma once
#include <array>
#include <vector>

#include "contact_table.hpp"
#include "world.hpp"

namespace dem2d {

using Tensor2 = std::array<double, 4>;  // xx, xy, yx, yy

// V_p sigma_p of every grain (unsymmetrised, N m), from the step's impulses.
// w_begin: angular velocities at the beginning of the step.
void grain_moment_sums(const World& w, const ContactTable& t, double h, double theta,
                       const std::vector<double>& w_begin, std::vector<Tensor2>& out);

// Stores sigma_p (symmetric part) into w.sxx, w.syy, w.sxy.
void grain_stresses(World& w, const std::vector<Tensor2>& sums);

struct RevStress {
  bool valid = false;  // false: no [rev] or no grain in the band
  double sxx = 0, syy = 0, sxy = 0;
};
// Band [lo, hi] of the height floor..piston (floor..top of the packing without piston).
RevStress rev_stress(const World& w, const std::vector<Tensor2>& sums, double lo, double hi);

// Principal stresses s1 >= s2 and phi1 = 1/2 atan2(2 sxy, sxx - syy) in (-pi/2, pi/2].
void principal(double sxx, double syy, double sxy, double& s1, double& s2, double& phi1);

}  // namespace dem2d
