// Re-breakage: fragments break again down to fragmentation.min_radius; a grain below it
// never breaks; max_generation, when given, caps the generations.
#include <gtest/gtest.h>

#include <algorithm>

#include "helpers.hpp"

using namespace dem2d;
using namespace dem2d_test;

namespace {
const char* kRebreakDisc = R"(name = "rebreak"
thickness = 0.01
duration = 0.015
output_interval = 0.001
stress_window = 0.0
[material]
density = 1000.0
friction = 0.2
compressive_strength = 5.0e6
tensile_strength = 0.5e6
[box]
width = 0.02
[piston]
gap = 0.0
control = "pressure"
mass = 0.001
pressure_rate = 1.0e9
[grains]
x = [0.01]
y = [0.005]
radius = [0.005]
[fragmentation]
enabled = true
)";

// A disc under a pressure ramp: it breaks at 393 N, its fragments carry the load on.
int max_generation_reached(const std::vector<std::string>& sets) {
  Scene sc = scene_from_text(kRebreakDisc, sets);
  Simulation sim(world_from_scene(sc), parameters_from_scene(sc));
  StepRecord rec;
  int gen = 0;
  double smallest_broken = 1;
  for (int s = 0; s < 1500; ++s) {  // 15 ms, up to 3 kN
    EXPECT_TRUE(sim.advance(rec));
    for (auto& b : rec.breakages) {
      gen = std::max(gen, b.generation + 1);
      smallest_broken = std::min(smallest_broken, b.radius);
    }
  }
  const auto& p = sim.params().frag;
  EXPECT_GE(smallest_broken, p.min_radius);
  return gen;
}
}  // namespace

TEST(Rebreak, FragmentsBreakAgainDownToTheLimit) {
  // The load runs through the a/3 fragments (1.67 mm, on the load axis): above a 1.5 mm
  // limit they break again; theirs (at most 0.83 mm) not.
  EXPECT_EQ(max_generation_reached({"fragmentation.min_radius=0.0015"}), 2);
}

TEST(Rebreak, NothingBelowTheLimitBreaks) {
  EXPECT_EQ(max_generation_reached({"fragmentation.min_radius=0.006"}), 0);
}

TEST(Rebreak, MaxGenerationCaps) {
  EXPECT_EQ(max_generation_reached({"fragmentation.min_radius=0.0015",
                                    "fragmentation.max_generation=1"}), 1);
}
