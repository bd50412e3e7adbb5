// The coloured sweep (contact_view.hpp, contact_kernel.hpp): AVX-512, AVX2 and scalar
// lanes, one or two threads give the same bits; it reaches the sequential order's fixed
// point.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "anderson.hpp"
#include "helpers.hpp"
#include "pyfmt.hpp"

using namespace dem2d;
using namespace dem2d_test;

namespace {
// The pressure twin's packing, 60 steps into the collapse under the ramp (a few hundred
// contacts of every regime), with a given solver order.
Simulation make(const std::vector<std::string>& sets) {
  std::vector<std::string> all = {"duration=0.002", "snapshot_times=[]", "piston.pressure_rate=1e9"};
  all.insert(all.end(), sets.begin(), sets.end());
  Scene sc = load_scene("scenes/oedometer32_pressure.toml", all);
  return Simulation(world_from_scene(sc), parameters_from_scene(sc));
}

std::vector<double> state(Simulation& sim) {
  std::vector<double> out;
  for (auto& b : sim.world().body) out.insert(out.end(), {b.vx, b.vy, b.w});
  for (auto& c : sim.stepper().contacts().c) out.insert(out.end(), {c.rn, c.rt});
  for (std::size_t i = 0; i < sim.world().n(); ++i) out.insert(out.end(), {sim.world().x[i], sim.world().y[i]});
  return out;
}

std::vector<double> run(const std::vector<std::string>& sets, Isa lanes, int steps = 60) {
  Simulation sim = make(sets);
  StepParams p = sim.stepper().params();
  p.max_isa = lanes;
  sim.stepper().set_params(p);
  StepRecord rec;
  for (int k = 0; k < steps; ++k) EXPECT_TRUE(sim.advance(rec));
  return state(sim);
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
}  // namespace

// Every lane width this processor has against the scalar lanes (the kernel, both of
// Anderson's passes and the residual: all of a step's coloured work).
TEST(Coloured, EveryLaneWidthGivesTheSameBits) {
  if (best_isa() == Isa::Scalar) GTEST_SKIP() << "no AVX2 here";
  const std::vector<std::string> sets = {"engine.reference.solve_order=coloured",
                                         "engine.reference.threads=1"};
  const std::vector<double> scalar = run(sets, Isa::Scalar);
  for (Isa lanes : {Isa::Avx2, Isa::Avx512})
    if (lanes <= best_isa()) {
      EXPECT_TRUE(same_bits(run(sets, lanes), scalar)) << isa_name(lanes);
    }
}

TEST(Coloured, OneOrTwoThreadsGiveTheSameBits) {
  EXPECT_TRUE(same_bits(
      run({"engine.reference.solve_order=coloured", "engine.reference.threads=1"}, best_isa(), 10),
      run({"engine.reference.solve_order=coloured", "engine.reference.threads=2"}, best_isa(), 10)));
}

TEST(Coloured, RerunsAreByteIdentical) {
  const std::vector<std::string> sets = {"engine.reference.solve_order=coloured"};
  EXPECT_TRUE(same_bits(run(sets, best_isa()), run(sets, best_isa())));
}

// Both orders converge each step to the same fixed point (to the tolerance): over a
// short window the trajectories agree to a few times the tolerance, and every step of
// both converges.
TEST(Coloured, ReachesTheSequentialFixedPoint) {
  const std::vector<std::string> tight = {"engine.reference.tolerance=1e-6",
                                          "engine.reference.max_iterations=100000"};
  auto with = [&](const char* order) {
    auto s = tight;
    s.push_back(std::string("engine.reference.solve_order=") + order);
    return s;
  };
  Simulation a = make(with("sequential")), b = make(with("coloured"));
  StepRecord ra, rb;
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(a.advance(ra));
    ASSERT_TRUE(b.advance(rb));
    EXPECT_TRUE(ra.info.solve.converged && rb.info.solve.converged)
        << k << ": " << ra.info.solve.residual << " " << rb.info.solve.residual << " "
        << ra.info.solve.iterations << " " << rb.info.solve.iterations;
  }
  // compare what is unique: velocities and positions (reactions of a hyperstatic
  // packing are not), and the piston force (window mean)
  const World &wa = a.world(), &wb = b.world();
  double vmax = 0, dv = 0, dx = 0;
  for (std::size_t i = 0; i < wa.n(); ++i) {
    vmax = std::max(vmax, std::hypot(wa.body[i].vx, wa.body[i].vy));
    dv = std::max(dv, std::hypot(wa.body[i].vx - wb.body[i].vx, wa.body[i].vy - wb.body[i].vy));
    dx = std::max(dx, std::hypot(wa.x[i] - wb.x[i], wa.y[i] - wb.y[i]));
  }
  // within what the tolerance allows (the residual is relative to the step's velocity
  // scale): 100 x 1e-6, where a different law or a lost contact would differ by O(1)
  EXPECT_LE(dv, 1e-4 * vmax);
  EXPECT_LE(dx, 1e-9);
  EXPECT_NEAR(ra.piston_force, rb.piston_force, 1e-4 * std::fabs(ra.piston_force));
}

// Anderson's sums over blocks of Anderson::kBlock slots: a lattice of 55 x 55 discs
// (about 8 700 contacts, three blocks) gives the same bits on one and two threads.
TEST(Coloured, OneOrTwoThreadsGiveTheSameBitsOverSeveralBlocks) {
  const double r = 0.005, h = r * std::sqrt(3.0);
  std::string csv = "x,y,radius\n";
  for (int row = 0; row < 55; ++row)
    for (int k = 0; k < 55; ++k)
      csv += py_repr((2 * k + 1 + row % 2) * r) + "," + py_repr(r + row * h) + ",0.005\n";
  const std::string d = temp_dir();
  write_file(d, "lattice.grains.csv", csv);
  const std::string scene = write_file(d, "lattice.toml",
      "name = \"lattice\"\nthickness = 0.01\ngravity = [0.0, -9.81]\nduration = 1.0\n"
      "output_interval = 1.0\nsnapshot_times = []\n[material]\ndensity = 1000.0\n"
      "friction = 0.2\ncompressive_strength = 5.0e6\n[box]\nwidth = 0.555\n[piston]\n"
      "y0 = " + py_repr(r + 54 * h + r) + "\ncontrol = \"pressure\"\nmass = 0.01\n"
      "pressure0 = 1.0e5\n[grains]\nfile = \"lattice.grains.csv\"\n[fragmentation]\nenabled = false\n");
  auto run = [&](const char* threads) {
    // 60 sweeps a step, no Newton or Lemke stage after them (their cost, not their bits)
    Scene sc = load_scene(scene, {"engine.reference.solve_order=coloured", threads,
                                  "engine.reference.max_iterations=60", "engine.reference.jam_window=0",
                                  "engine.reference.newton_iterations=0",
                                  "engine.reference.pivot_contacts=0"});
    Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
    StepRecord rec;
    for (int k = 0; k < 2; ++k) sim.advance(rec);
    EXPECT_GT(sim.stepper().contacts().c.size(), 2 * Anderson::kBlock);
    return state(sim);
  };
  EXPECT_TRUE(same_bits(run("engine.reference.threads=1"), run("engine.reference.threads=2")));
}

// The residual of a view, AVX2 against scalar lanes, bit for bit: on the pressure twin's
// packing 60 steps into the collapse (every regime present), impulses as the solve left
// them and then perturbed (so that separation, stick and slip all project).
TEST(Coloured, ResidualAvx2AndScalarGiveTheSameBits) {
  if (best_isa() == Isa::Scalar) GTEST_SKIP() << "no AVX2 here";
  Simulation sim = make({"engine.reference.solve_order=coloured"});
  StepRecord rec;
  for (int k = 0; k < 60; ++k) ASSERT_TRUE(sim.advance(rec));
  std::vector<Contact> c = sim.stepper().contacts().c;
  ASSERT_GT(c.size(), 40u);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1)
      for (std::size_t a = 0; a < c.size(); ++a) {
        c[a].rn *= (a % 3 == 0) ? -1.0 : 1.5;
        c[a].rt += (a % 2 ? 1.0 : -1.0) * c[a].mu * std::fabs(c[a].rn);
      }
    ContactView v;
    v.build(c, sim.world().body.data(), sim.world().n(), nullptr, nullptr, nullptr, nullptr, 1);
    const double s = view_residual(v, 0.7, 1e-3, Isa::Scalar), x = view_residual(v, 0.7, 1e-3, Isa::Avx2);
    EXPECT_GT(s, 0.0);
    EXPECT_EQ(std::memcmp(&s, &x, sizeof s), 0) << s << " " << x;
  }
}
