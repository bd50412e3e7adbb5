// Failure where the method fails: a rigid disc squeezed between the floor and a piston
// driven at constant speed has no solution. Gauss-Seidel must flag every such step
// (converged = 0), count it, keep going (or stop when the scene says so), and the
// impulse must grow with the iteration cap. NaN/Inf ends a run as "unstable".
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"
#include "run.hpp"

using namespace dem2d;
using namespace dem2d_test;

namespace {
const char* kJam = R"(name = "jam"
thickness = 0.01
gravity = [0.0, -9.81]
duration = 0.0005
output_interval = 0.0001
[material]
density = 1000.0
friction = 0.2
[box]
width = 0.02
[piston]
y0 = 0.01
control = "velocity"
velocity = 0.5
[grains]
x = [0.01]
y = [0.005]
radius = [0.005]
)";

double piston_force_with_cap(int cap) {
  // Plain Gauss-Seidel: its impulses grow linearly with the sweeps along the jam's
  // self-stress (Anderson's extrapolation, refused there, makes them erratic instead).
  Scene sc = scene_from_text(kJam, {"engine.reference.max_iterations=" + std::to_string(cap),
                                    "engine.reference.jam_window=0",
                                    "engine.reference.anderson_memory=0"});
  Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
  StepRecord rec;
  EXPECT_TRUE(sim.advance(rec));
  EXPECT_FALSE(rec.info.solve.converged);
  EXPECT_EQ(rec.info.solve.iterations, cap);
  return rec.piston_force;
}
}  // namespace

TEST(Jam, EveryStepFlaggedNotConverged) {
  Scene sc = scene_from_text(kJam);
  Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
  StepRecord rec;
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(sim.advance(rec));
    EXPECT_FALSE(rec.info.solve.converged) << "step " << k;
    EXPECT_TRUE(rec.info.solve.jammed || rec.info.solve.iterations == 1000);
    EXPECT_GT(rec.info.solve.residual, 1e-3);
  }
}

TEST(Jam, ImpulseGrowsWithTheCap) {
  const double f100 = piston_force_with_cap(100), f1000 = piston_force_with_cap(1000);
  EXPECT_GT(f1000, 5 * f100);  // no solution: the answer is whatever the cap makes it
}

TEST(Jam, RunReportsNotConvergedAndExit3) {
  std::string d = temp_dir();
  std::string scene = write_file(d, "jam.toml", kJam);
  RunOptions o;
  o.scene = scene;
  o.out = d + "/out";
  EXPECT_EQ(run_command(o), 3);
  std::string meta = slurp(d + "/out/run.json");
  EXPECT_NE(meta.find("\"status\": \"not_converged\""), std::string::npos);
  EXPECT_NE(meta.find("\"not_converged\": 50"), std::string::npos);  // all 50 steps
  // stats.solves: every step ended by the jam detector (60 sweeps: three windows of 20).
  auto field = [&](const std::string& ending, const std::string& key) {
    size_t at = meta.find("\"" + key + "\": ", meta.find("\"" + ending + "\": {"));
    return at == std::string::npos ? -1.0 : std::stod(meta.substr(at + key.size() + 4));
  };
  EXPECT_EQ(field("jam_detected", "steps"), 50);
  EXPECT_EQ(field("jam_detected", "sweeps"), 50 * 60);
  EXPECT_EQ(field("converged", "steps"), 0);
  EXPECT_EQ(field("iteration_cap", "steps"), 0);
  std::string hist = slurp(d + "/out/history.csv");
  EXPECT_EQ(hist.find(",1,0.0"), std::string::npos);  // no row claims converged = 1...
  // ... and every row's converged column is 0.
  size_t rows = 0, zeros = 0, pos = hist.find('\n') + 1;
  while (pos < hist.size()) {
    size_t e = hist.find('\n', pos);
    std::string line = hist.substr(pos, e - pos);
    ++rows;
    // converged is the second-to-last column.
    size_t last = line.rfind(','), prev = line.rfind(',', last - 1);
    if (line.substr(prev + 1, last - prev - 1) == "0") ++zeros;
    pos = e + 1;
  }
  EXPECT_EQ(rows, 6u);
  EXPECT_EQ(zeros, rows);
}

TEST(Jam, StopOption) {
  std::string d = temp_dir();
  std::string scene = write_file(d, "jam.toml", kJam);
  RunOptions o;
  o.scene = scene;
  o.out = d + "/out";
  o.sets = {"engine.reference.on_not_converged=stop"};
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
