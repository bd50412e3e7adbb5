// Failure where the method fails: a rigid disc squeezed between the floor and a piston
// driven at constant speed has no solution. Gauss-Seidel must flag every such step
// (converged = 0), count it, keep going (or stop when the scene says so), and the
// impulse must grow with the iteration cap. NaN/Inf ends a run as "unstable".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "helpers.hpp"
#include "run.hpp"

using namespace dem2d;
using namespace dem2d_test;

namespace {

double piston_force_with_cap(int cap) {
  // Plain Gauss-Seidel: its impulses grow linearly with the sweeps along the jam's
  // self-stress (Anderson's extrapolation, refused there, makes them erratic instead).
  Scene sc = scene_from_text(kJamScene, {"engine.reference.max_iterations=" + std::to_string(cap),
                                    "engine.reference.jam_window=0",
                                    "engine.reference.anderson_memory=0",
                                    "engine.reference.newton_iterations=0"});
  Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
  StepRecord rec;
  EXPECT_TRUE(sim.advance(rec));
  EXPECT_FALSE(rec.info.solve.converged);
  EXPECT_EQ(rec.info.solve.iterations, cap);
  return rec.piston_force;
}
}  // namespace

TEST(Jam, EveryStepFlaggedNotConverged) {
  Scene sc = scene_from_text(kJamScene);
  Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
  StepRecord rec;
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(sim.advance(rec));
    EXPECT_FALSE(rec.info.solve.converged) << "step " << k;
    EXPECT_TRUE(rec.info.solve.jammed || rec.info.solve.iterations == 3000);
    // and every step carries the proof that it has no solution
    EXPECT_TRUE(rec.info.certificate_ran && rec.info.certificate.infeasible) << k;
    EXPECT_GT(rec.info.solve.residual, 1e-3);
  }
}

TEST(Jam, ImpulseGrowsWithTheCap) {
  const double f100 = piston_force_with_cap(100), f1000 = piston_force_with_cap(1000);
  EXPECT_GT(f1000, 5 * f100);  // no solution: the answer is whatever the cap makes it
}

// The run proves at its first step that there is no solution (the LP's Farkas ray,
// certificate.hpp), says so, stops there and breaks nothing.
TEST(Jam, RunProvesNoSolutionAndStops) {
  std::string d = temp_dir();
  std::string scene = write_file(d, "jam.toml", kJamScene);
  RunOptions o;
  o.scene = scene;
  o.out = d + "/out";
  EXPECT_EQ(run_command(o), 3);
  std::string meta = slurp(d + "/out/run.json");
  EXPECT_NE(meta.find("\"status\": \"infeasible\""), std::string::npos);
  EXPECT_NE(meta.find("\"infeasible\": 1"), std::string::npos);
  EXPECT_NE(meta.find("\"steps\": 1,"), std::string::npos);
  EXPECT_NE(meta.find("has no solution: infeasible: a ray"), std::string::npos);
  EXPECT_NE(meta.find("\"breakages\": 0"), std::string::npos);
  // the one row (step 1) says not converged
  std::string hist = slurp(d + "/out/history.csv");
  EXPECT_EQ(std::count(hist.begin(), hist.end(), '\n'), 2);
}

// on_not_converged = "stop": a step that stays unconverged (Gauss-Seidel capped at one
// sweep, no Newton stage) ends the run at once.
TEST(Jam, StopOption) {
  std::string d = temp_dir();
  std::string scene = write_file(d, "col.toml", slurp("scenes/verification/column.toml"));
  RunOptions o;
  o.scene = scene;
  o.out = d + "/out";
  o.sets = {"engine.reference.on_not_converged=stop", "engine.reference.max_iterations=1",
            "engine.reference.newton_iterations=0"};
  EXPECT_EQ(run_command(o), 3);
  std::string meta = slurp(d + "/out/run.json");
  EXPECT_NE(meta.find("\"steps\": 1,"), std::string::npos);
  EXPECT_NE(meta.find("\"status\": \"not_converged\""), std::string::npos);
}

TEST(Unstable, DivergingGammaEndsTheRun) {
  std::string d = temp_dir();
  std::string scene = write_file(d, "col.toml", slurp("scenes/verification/column.toml"));
  RunOptions o;
  o.scene = scene;
  o.out = d + "/out";
  o.sets = {"engine.reference.gamma=50", "engine.reference.max_iterations=100000",
            "engine.reference.jam_window=0"};
  EXPECT_EQ(run_command(o), 3);
  std::string meta = slurp(d + "/out/run.json");
  EXPECT_NE(meta.find("\"status\": \"unstable\""), std::string::npos);
  EXPECT_NE(meta.find("\"unstable\": 1"), std::string::npos);
  EXPECT_NE(meta.find("NaN/Inf"), std::string::npos);
}
