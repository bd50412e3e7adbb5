// Contact detection is O(p): the number of candidate pairs examined per grain, and of
// contacts per grain, stay constant as the packing grows.
#include <gtest/gtest.h>

#include <cmath>

#include "contact_table.hpp"
#include "rng.hpp"

using namespace dem2d;

namespace {
// A square-ish lattice packing of p discs with random radii and jitter, touching-ish.
World lattice(long p) {
  World w;
  const long nx = static_cast<long>(std::sqrt(static_cast<double>(p)));
  w.width = nx * 0.0102 + 0.001;
  w.thickness = 0.01;
  Rng rng(7);
  for (long k = 0; k < p; ++k) {
    const long i = k % nx, j = k / nx;
    const double r = rng.uniform(0.0045, 0.005);
    w.add_grain(k, -1, 0, 0.0056 + 0.0102 * i + rng.uniform(-2e-4, 2e-4),
                0.0056 + 0.0102 * j + rng.uniform(-2e-4, 2e-4), r, 1000, 0, 0, 0);
  }
  w.finish_bodies();
  return w;
}
}  // namespace

TEST(Grid, CandidatePairsGrowLinearly) {
  double pairs_per_grain[3], contacts_per_grain[3];
  const long sizes[3] = {1000, 4000, 16000};
  for (int k = 0; k < 3; ++k) {
    World w = lattice(sizes[k]);
    CellGrid grid;
    ContactTable old, t;
    DetectStats st = detect_contacts(w, 0.05, 1e-5, grid, old, t);
    pairs_per_grain[k] = static_cast<double>(st.pairs_tested) / sizes[k];
    contacts_per_grain[k] = static_cast<double>(t.size()) / sizes[k];
    EXPECT_GT(t.size(), 0u);
  }
  for (int k = 1; k < 3; ++k) {
    EXPECT_NEAR(pairs_per_grain[k] / pairs_per_grain[0], 1.0, 0.15) << sizes[k];
    EXPECT_NEAR(contacts_per_grain[k] / contacts_per_grain[0], 1.0, 0.15) << sizes[k];
  }
  EXPECT_LT(pairs_per_grain[2], 20.0);  // a few neighbours, not p
}
