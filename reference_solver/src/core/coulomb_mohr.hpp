// Coulomb-Mohr on the principal stresses s1 >= s2 (tension positive), strengths > 0:
//   both tensile (s2 >= 0):      fails when s1 >= sigma_t
//   both compressive (s1 <= 0):  fails when s2 <= -sigma_c
//   mixed (s1 > 0 > s2):         fails when s1/sigma_t - s2/sigma_c >= 1
// The three pieces meet continuously at s2 = 0 and s1 = 0.
#pragma once

namespace dem2d {

enum class Quadrant { Tension, Compression, Mixed };

inline Quadrant cm_quadrant(double s1, double s2) {
  if (s2 >= 0) return Quadrant::Tension;
  if (s1 <= 0) return Quadrant::Compression;
  return Quadrant::Mixed;
}

inline bool coulomb_mohr_fails(double s1, double s2, double sigma_t, double sigma_c) {
  switch (cm_quadrant(s1, s2)) {
    case Quadrant::Tension: return s1 >= sigma_t;
    case Quadrant::Compression: return s2 <= -sigma_c;
    case Quadrant::Mixed: return s1 / sigma_t - s2 / sigma_c >= 1.0;
  }
  return false;
}

}  // namespace dem2d
