// Semismooth Newton, the second stage of the step's contact solve: its Jacobian against
// finite differences, exact answers on statics (a disc on the floor, a column), a
// hyperstatic cluster (singular W), a packing under a pressure-driven piston (the piston
// couples all its contacts) finished from a capped Gauss-Seidel, determinism, a jam (no
// solution: not converged, finite), and `local-solve --newton` on a dumped step.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <thread>

#include "delassus.hpp"
#include "fc2d.hpp"
#include "local_solve.hpp"
#include "helpers.hpp"
#include "natural_map.hpp"
#include "newton.hpp"
#include "newton_speculation.hpp"
#include "run.hpp"
#include "step_problem.hpp"

using namespace dem2d;
using namespace dem2d_test;

namespace {

// Three discs stacked exactly (gaps 0), at rest.
const char* kColumn = R"(name = "column"
thickness = 0.01
gravity = [0.0, -9.81]
duration = 0.01
output_interval = 0.001
[material]
density = 1000.0
friction = 0.2
[box]
width = 0.04
[grains]
x = [0.02, 0.02, 0.02]
y = [0.005, 0.014, 0.021]
radius = [0.005, 0.004, 0.003]
)";

// Two discs filling the box's width, a third on top of them: 7 contacts (14 unknowns) on
// 9 DOFs, W singular; the floor contacts stick.
const char* kPyramid = R"(name = "pyramid"
thickness = 0.01
gravity = [0.0, -9.81]
duration = 0.01
output_interval = 0.001
[material]
density = 1000.0
friction = 0.5
[box]
width = 0.02
[grains]
x = [0.005, 0.015, 0.01]
y = [0.005, 0.005, 0.013660254037844387]
radius = [0.005, 0.005, 0.005]
)";

const double kT = 0.01, kRho = 1000.0, kG = 9.81, kH = 1e-5;
double mass(double r) { return kRho * M_PI * r * r * kT; }

// max |v - (v_free + M^-1 H^T r)| over the bodies, recomputed from the table.
double consistency(StepProblem& p) {
  std::vector<Body> v = p.metric.free;
  for (const Contact& c : p.contacts()) push_impulse(c, v.data(), c.rn, c.rt);
  double e = 0;
  for (std::size_t k = 0; k < p.nbodies(); ++k)
    e = std::max({e, std::fabs(v[k].vx - p.bodies()[k].vx), std::fabs(v[k].vy - p.bodies()[k].vy),
                  std::fabs(v[k].w - p.bodies()[k].w)});
  return e;
}

double normal_impulse(StepProblem& p, int i, int j) {
  for (const Contact& c : p.contacts())
    if (c.i == i && c.j == j) return c.rn;
  return NAN;
}

}  // namespace

// J = A + B W against central differences of Phi(r) = natural_map(r, W r + q), at random
// points, wherever the regime and sign(u_t) do not change within the stencil.
TEST(NaturalMap, JacobianMatchesFiniteDifferences) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const int m = 5;
  int checked[3] = {0, 0, 0};
  for (int trial = 0; trial < 300; ++trial) {
    // W = H M^-1 H^T of random contacts among 3 discs and a wall.
    std::vector<Contact> cs;
    std::vector<Body> b(4, Body{0, 0, 0, 1.0, 1.0, 2.0});
    b[3] = Body{0, 0, 0, 0, 0, 0};
    const int pairs[m][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {2, 3}};
    for (auto& pr : pairs) {
      const double ang = M_PI * U(gen);
      cs.push_back(Contact{pr[0], pr[1], std::cos(ang), std::sin(ang), 0.5 + 0.3 * U(gen),
                           pr[1] == 3 ? 0.0 : 0.5 + 0.3 * U(gen), 0, 0, 0, 0, 0});
    }
    const SparseRows W = delassus(cs, b.data(), b.size());
    const Eigen::MatrixXd Wd(W);
    Eigen::VectorXd r(2 * m), q(2 * m);
    for (int e = 0; e < 2 * m; ++e) r[e] = U(gen), q[e] = U(gen);
    const double mu = 0.3, rho[m] = {0.7, 1.1, 0.4, 0.9, 1.3};
    auto phi = [&](const Eigen::VectorXd& x, Eigen::VectorXd& out, NaturalMapRow* rows) {
      const Eigen::VectorXd u = Wd * x + q;
      out.resize(2 * m);
      for (int a = 0; a < m; ++a) {
        NaturalMapRow row = natural_map(x[2 * a], x[2 * a + 1], u[2 * a], u[2 * a + 1], mu, rho[a]);
        out[2 * a] = row.phi[0];
        out[2 * a + 1] = row.phi[1];
        if (rows) rows[a] = row;
      }
      return u;
    };
    NaturalMapRow rows[m];
    Eigen::VectorXd f0;
    const Eigen::VectorXd u0 = phi(r, f0, rows);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2 * m, 2 * m);
    for (int a = 0; a < m; ++a)
      for (int p = 0; p < 2; ++p) {
        for (int c = 0; c < 2; ++c) J(2 * a + p, 2 * a + c) += rows[a].A[2 * p + c];
        for (int q2 = 0; q2 < 2; ++q2) J.row(2 * a + p) += rows[a].B[2 * p + q2] * Wd.row(2 * a + q2);
      }
    const double h = 1e-6;
    for (int j = 0; j < 2 * m; ++j) {
      Eigen::VectorXd rp = r, rm = r, fp, fm;
      rp[j] += h;
      rm[j] -= h;
      NaturalMapRow rwp[m], rwm[m];
      const Eigen::VectorXd up = phi(rp, fp, rwp), um = phi(rm, fm, rwm);
      bool smooth = true;
      for (int a = 0; a < m; ++a)
        smooth = smooth && rwp[a].regime == rows[a].regime && rwm[a].regime == rows[a].regime &&
                 (up[2 * a + 1] > 0) == (u0[2 * a + 1] > 0) &&
                 (um[2 * a + 1] > 0) == (u0[2 * a + 1] > 0) &&
                 std::memcmp(rwp[a].A, rows[a].A, sizeof rows[a].A) == 0 &&
                 std::memcmp(rwm[a].A, rows[a].A, sizeof rows[a].A) == 0;
      if (!smooth) continue;
      const Eigen::VectorXd fd = (fp - fm) / (2 * h);
      for (int e = 0; e < 2 * m; ++e)
        ASSERT_NEAR(fd[e], J(e, j), 1e-7 * (1 + std::fabs(J(e, j)))) << "trial " << trial;
      for (int a = 0; a < m; ++a)
        if (J.col(j).segment(2 * a, 2).norm() > 0) ++checked[static_cast<int>(rows[a].regime)];
    }
  }
  // Each regime's blocks were exercised.
  for (int g = 0; g < 3; ++g) EXPECT_GT(checked[g], 50) << "regime " << g;
}

TEST(Newton, DiscOnTheFloorGetsExactlyItsWeightTimesH) {
  auto p = capture_step(kDiscScene, {}, 0, 1);
  ASSERT_EQ(p->contacts().size(), 1u);
  p->cold();
  const NewtonResult r = newton_solve(p->contacts(), p->bodies(), p->nbodies(), p->metric,
                                      p->options(1e-12));
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.residual, 1e-12);
  EXPECT_LE(r.iterations, 5);
  const double mgh = mass(0.005) * kG * kH;
  EXPECT_LE(rel(p->contacts()[0].rn, mgh), 1e-12);
  EXPECT_LE(std::fabs(p->contacts()[0].rt), 1e-12 * mgh);
  EXPECT_LE(std::fabs(p->bodies()[0].vy), 1e-15);
  EXPECT_LE(consistency(*p), 1e-18);
}

TEST(Newton, ColumnContactsCarryTheWeightsAbove) {
  auto p = capture_step(kColumn, {}, 0, 1);
  ASSERT_EQ(p->contacts().size(), 3u);
  p->cold();
  const NewtonResult r = newton_solve(p->contacts(), p->bodies(), p->nbodies(), p->metric,
                                      p->options(1e-12));
  EXPECT_TRUE(r.converged);
  // The decimal positions leave gaps of round-off size (1e-18 m), which the gap shift lets
  // close at 1e-13 m/s: 1e-9 of g h, hence 1e-8 here (as in test_statics).
  const double w0 = mass(0.005) * kG * kH, w1 = mass(0.004) * kG * kH, w2 = mass(0.003) * kG * kH;
  const int floor = 3 + kFloor;
  EXPECT_LE(rel(normal_impulse(*p, 0, floor), w0 + w1 + w2), 1e-8);
  EXPECT_LE(rel(normal_impulse(*p, 0, 1), w1 + w2), 1e-8);
  EXPECT_LE(rel(normal_impulse(*p, 1, 2), w2), 1e-8);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_LE(std::fabs(p->bodies()[k].vy), 1e-8 * kG * kH);
  EXPECT_LE(consistency(*p), 1e-18);
}

TEST(Newton, HyperstaticStickingClusterWithSingularW) {
  auto p = capture_step(kPyramid, {}, 0, 1);
  auto& cs = p->contacts();
  ASSERT_EQ(cs.size(), 7u);  // 2 floor, left, right, 0-1, 0-2, 1-2
  const Eigen::MatrixXd W(delassus(cs, p->bodies(), p->nbodies()));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(W);
  int null = 0;
  for (int e = 0; e < W.rows(); ++e) null += eig.eigenvalues()[e] < 1e-12 * eig.eigenvalues().maxCoeff();
  EXPECT_GE(null, 5);  // 14 unknowns, 9 DOFs
  p->cold();
  const NewtonResult r = newton_solve(cs, p->bodies(), p->nbodies(), p->metric, p->options(1e-10));
  EXPECT_TRUE(r.converged) << r.residual;
  EXPECT_TRUE(r.finite);
  EXPECT_LE(consistency(*p), 1e-18);
  // At rest, the floor carries the three weights; the contacts stick.
  double floor = 0, scale = 3 * mass(0.005) * kG * kH;
  for (const Contact& c : cs)
    if (c.j == 3 + kFloor) floor += c.rn;
  EXPECT_LE(rel(floor, scale), 1e-8);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_LE(std::fabs(p->bodies()[k].vx), 1e-9 * kG * kH);
    EXPECT_LE(std::fabs(p->bodies()[k].vy), 1e-9 * kG * kH);
  }
}

// The oedometer's packing under the pressure-driven piston (one vertical DOF coupling
// all of its contacts), a few steps in: Newton finishes 5 Gauss-Seidel sweeps, its state
// is consistent, and a rerun is byte-identical.
TEST(Newton, FinishesCappedGaussSeidelUnderAPressurePiston) {
  const Scene sc = load_scene("scenes/oedometer32_pressure.toml",
                              {"engine.reference.tolerance=1e-8"});
  std::vector<double> first;
  for (int run = 0; run < 2; ++run) {
    auto p = capture_step(sc, 30, 5);
    EXPECT_FALSE(p->info.solve.converged);
    bool piston = false;
    for (const Contact& c : p->contacts())
      piston = piston || c.j == static_cast<int>(p->world.n()) + kPiston;
    EXPECT_TRUE(piston);
    const NewtonResult r = newton_solve(p->contacts(), p->bodies(), p->nbodies(), p->metric,
                                        p->options(1e-8));
    EXPECT_TRUE(r.converged) << r.residual;
    EXPECT_LE(r.residual, 1e-8);
    EXPECT_EQ(r.residual, contact_residual(p->contacts(), p->bodies(), p->rho,
                                           p->info.qnorm, p->stepper->contacts().qn.data(),
                                           p->stepper->contacts().qt.data()));
    EXPECT_LE(consistency(*p), 1e-16);
    std::vector<double> state;
    for (const Contact& c : p->contacts()) state.insert(state.end(), {c.rn, c.rt});
    for (std::size_t k = 0; k < p->nbodies(); ++k)
      state.insert(state.end(), {p->bodies()[k].vx, p->bodies()[k].vy, p->bodies()[k].w});
    if (run == 0) first = state;
    else EXPECT_EQ(std::memcmp(first.data(), state.data(), state.size() * sizeof(double)), 0);
  }
}

// The single disc squeezed by the velocity piston has no solution: Newton gives up (stall
// or cap), finite, with the state consistent.
TEST(Newton, JamIsNotConvergedAndStaysFinite) {
  auto p = capture_step(kJamScene, {}, 0, 20);
  NewtonOptions o = p->options(1e-6);
  o.max_iterations = 30;
  const NewtonResult r = newton_solve(p->contacts(), p->bodies(), p->nbodies(), p->metric, o);
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(r.finite);
  EXPECT_LE(r.iterations, 30);
  EXPECT_TRUE(r.stalled || r.iterations == 30);
  EXPECT_GT(r.residual, 1e-3);
  EXPECT_LE(consistency(*p), 1e-15);
}

TEST(Newton, LocalSolveOnADumpedStep) {
  const std::string dump = dump_column_step(1);
  Fc2dProblem p = read_fc2d(dump);
  LocalSolveOptions lo;
  lo.tolerance = 1e-12;
  lo.newton_only = true;
  LocalSolveResult r = local_solve(p, lo);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_GT(r.newton.iterations, 0);
  EXPECT_LE(r.residual, 1e-12);
  // GS first, Newton only if needed: 3 sweeps are not enough at 1e-12.
  lo.newton_only = false;
  lo.newton = true;
  lo.max_iterations = 3;
  r = local_solve(p, lo);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(local_solve_command({dump, "--tolerance", "1e-12", "--max-iterations",
                                 "3", "--newton"}), 0);
}

// The cold try run ahead (newton_speculation.hpp) is newton_iterate's cold try: on a
// captured step whose warm try stops unconverged (warm_iterations 2), newton_solve with it
// gives the bits and counts it gives alone. Nothing started, cancelled, or begun at another
// iteration: take() has nothing, and newton_solve runs the try itself.
TEST(Newton, ColdTryAheadIsTheColdTry) {
  const Scene sc = load_scene("scenes/oedometer32_pressure.toml",
                              {"engine.reference.tolerance=1e-8"});
  auto state = [](StepProblem& p) {
    std::vector<double> s;
    for (const Contact& c : p.contacts()) s.insert(s.end(), {c.rn, c.rt});
    for (std::size_t k = 0; k < p.nbodies(); ++k)
      s.insert(s.end(), {p.bodies()[k].vx, p.bodies()[k].vy, p.bodies()[k].w});
    return s;
  };
  auto alone = capture_step(sc, 30, 5);
  NewtonOptions o = alone->options(1e-8);
  o.warm_iterations = 2;
  const NewtonResult a = newton_solve(alone->contacts(), alone->bodies(), alone->nbodies(),
                                      alone->metric, o);
  ASSERT_EQ(a.restarts, 1) << "the warm try should stop unconverged";
  EXPECT_TRUE(a.converged);

  ColdTryAhead ahead;
  EXPECT_TRUE(ahead.take(cold_try_first(o)).r.empty());  // nothing started
  auto p = capture_step(sc, 30, 5);
  ASSERT_TRUE(ahead.start(p->contacts(), p->bodies(), p->nbodies(), p->metric, o));
  ahead.cancel();
  EXPECT_TRUE(ahead.take(cold_try_first(o)).r.empty());  // cancelled
  for (int first : {cold_try_first(o) + 1, cold_try_first(o)}) {
    p = capture_step(sc, 30, 5);
    // the worker may still be stopping the cancelled try: start once it is free
    while (!ahead.start(p->contacts(), p->bodies(), p->nbodies(), p->metric, o)) std::this_thread::yield();
    bool taken = false;
    const NewtonResult b = newton_solve(p->contacts(), p->bodies(), p->nbodies(), p->metric, o,
                                        [&](int f) {
                                          NewtonTry t = ahead.take(f == cold_try_first(o) ? first : -1);
                                          taken = !t.r.empty();
                                          return t;
                                        });
    EXPECT_EQ(taken, first == cold_try_first(o)) << first;
    EXPECT_EQ(state(*alone), state(*p)) << first;
    EXPECT_EQ(b.residual, a.residual);
    EXPECT_EQ(b.iterations, a.iterations);
    EXPECT_EQ(b.factorizations, a.factorizations);
    EXPECT_EQ(b.line_search_failures, a.line_search_failures);
    EXPECT_EQ(b.restarts, a.restarts);
  }
  EXPECT_EQ(ahead.started(), 3);
  EXPECT_EQ(ahead.used(), 1);
}
