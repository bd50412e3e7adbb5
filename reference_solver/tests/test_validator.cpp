// The scene validator on bad inputs: exit-2 messages exactly as comparison/scene.py
// words them (the full differential test against Python is validator_diff.py).
#include <gtest/gtest.h>

#include "helpers.hpp"
#include "run.hpp"

using namespace dem2d;
using namespace dem2d_test;

namespace {
const char* kGood = R"(name = "t"
thickness = 0.01
duration = 0.01
output_interval = 0.001
[material]
density = 1000.0
friction = 0.2
[box]
width = 0.04
[piston]
y0 = 0.05
velocity = 0.5
[grains]
x = [0.01, 0.02]
y = [0.005, 0.005]
radius = [0.005, 0.005]
)";
std::string err(const std::string& text, const std::vector<std::string>& sets = {}) {
  std::string d = temp_dir();
  std::string p = write_file(d, "x.toml", text);
  std::string e = scene_error(p, sets);
  if (e.compare(0, p.size() + 2, p + ": ") == 0) e = e.substr(p.size() + 2);
  return e;
}
}  // namespace

TEST(Validator, GoodSceneIsValid) { EXPECT_EQ(err(kGood), ""); }

TEST(Validator, WrongTypeFromOverride) {
  EXPECT_EQ(err(kGood, {"piston.velocity=fast"}),
            "[piston] velocity: expected a number, got \"fast\" (from --set piston.velocity=fast)");
}

TEST(Validator, UnknownKey) {
  EXPECT_EQ(err(std::string(kGood) + "[engine.reference]\nspeed = 1\n"),
            "[engine.reference] speed: unknown key (known here: alert, anderson_memory, cold_try_after, dt, "
            "gamma, jam_window, local_iterations, max_iterations, newton_iterations, "
            "on_not_converged, pivot_contacts, solve_order, theta, threads, tolerance)");
}

TEST(Validator, Bounds) {
  EXPECT_EQ(err(kGood, {"engine.reference.theta=0.3"}),
            "[engine.reference] theta: expected a number >= 0.5, got 0.3 (from --set "
            "engine.reference.theta=0.3)");
  EXPECT_EQ(err(kGood, {"thickness=0"}),
            "thickness: expected a number > 0.0, got 0 (from --set thickness=0)");
}

TEST(Validator, MissingRequiredWhenApplicable) {
  EXPECT_EQ(err(kGood, {"piston.control=pressure"}),
            "[piston] mass: missing (required, kg: Mass of the dynamic piston (pressure: gravity "
            "acts on it too; press: its weight is carried by the press).)");
  EXPECT_EQ(err(kGood, {"piston.control=press", "piston.mass=0.01"}),
            "[piston] stiffness: missing (required, N/m: Stiffness of the press between "
            "crosshead and piston (frame and load cell). Integrated implicitly by the reference "
            "(no step limit), explicitly by YADE (its step stays below 2 sqrt(mass/stiffness)).)");
}

TEST(Validator, Geometry) {
  EXPECT_EQ(err(kGood, {"grains.x=[0.01, 0.0195]"}),
            "[grains] grain 0: overlaps grain 1 by 0.0005 m (expected at most touching)");
  EXPECT_EQ(err(kGood, {"piston.y0=0.009"}),
            "[grains] grain 0: top 0.01 is above the piston y0 = 0.009 (expected below it)");
  EXPECT_EQ(err(kGood, {"box.width=0.024"}),
            "[grains] grain 1: crosses the right wall x = 0.024 (expected inside the box)");
}

TEST(Validator, GrainsFileMissing) {
  std::string text = kGood;
  text = text.substr(0, text.find("[grains]")) + "[grains]\nfile = \"nope.csv\"\n";
  std::string d = temp_dir();
  std::string p = write_file(d, "x.toml", text);
  EXPECT_EQ(scene_error(p), p + ": [grains] file: no such file \"" + d + "/nope.csv\"");
}

TEST(Validator, RunWritesNothingOnBadInput) {
  std::string d = temp_dir();
  RunOptions o;
  o.scene = write_file(d, "x.toml", kGood);
  o.sets = {"piston.velocity=fast"};
  o.out = d + "/out";
  EXPECT_EQ(run_command(o), 2);
  EXPECT_FALSE(std::ifstream(d + "/out/run.json").good());
  EXPECT_FALSE(std::ifstream(d + "/out.partial/run.json").good());
}

TEST(Validator, InvalidToml) {
  EXPECT_EQ(err("name = ").substr(0, 13), "invalid TOML:");
}
