// Two runs of the same scene give byte-identical output (run.json apart from its wall
// time, start time and the "timing" measurements).
#include <gtest/gtest.h>

#include <filesystem>

#include "helpers.hpp"
#include "json.hpp"
#include "parallel.hpp"
#include "run.hpp"

using namespace dem2d;
using namespace dem2d_test;
namespace fs = std::filesystem;

namespace {
// 20 discs in a 4 x 5 lattice with jitter, a velocity piston, fragmentation: contacts,
// impacts, breakages and a jam within a short run.
std::string scene_text() {
  std::string x, y, r;
  for (int k = 0; k < 20; ++k) {
    int i = k % 4, j = k / 4;
    char b[64];
    std::snprintf(b, sizeof b, "%s%.6f", k ? ", " : "", 0.006 + 0.0105 * i + 0.0003 * (j % 2));
    x += b;
    std::snprintf(b, sizeof b, "%s%.6f", k ? ", " : "", 0.0051 + 0.0102 * j);
    y += b;
    r += std::string(k ? ", " : "") + (k % 3 ? "0.005" : "0.0045");
  }
  return "name = \"det\"\nthickness = 0.01\ngravity = [0.0, -9.81]\nduration = 0.01\n"
         "output_interval = 0.0005\nsnapshot_times = [0.0, 0.005, 0.01]\n"
         "[material]\ndensity = 1000.0\nfriction = 0.3\ncompressive_strength = 2.0e5\n"
         "tensile_strength = 0.2e5\n[box]\nwidth = 0.0445\n[piston]\ny0 = 0.056\n"
         "control = \"velocity\"\nvelocity = 1.0\n[grains]\nx = [" + x + "]\ny = [" + y +
         "]\nradius = [" + r + "]\n[fragmentation]\nenabled = true\n[rev]\nband = [0.3, 0.7]\n";
}

// run.json without the clock's fields (parsed: "timing" holds nested objects).
std::string strip_volatile(const std::string& meta) {
  Json j = Json::parse(meta);
  for (const char* k : {"wall_seconds", "started", "timing"}) j.erase(k);
  return j.dump(2);
}
}  // namespace

TEST(Determinism, TwoRunsAreByteIdentical) {
  std::string d = temp_dir();
  std::string scene = write_file(d, "det.toml", scene_text());
  RunOptions o;
  o.scene = scene;
  o.out = d + "/a";
  int rc = run_command(o);
  EXPECT_TRUE(rc == 0 || rc == 3);
  o.out = d + "/b";
  EXPECT_EQ(run_command(o), rc);
  const std::string breakage = slurp(d + "/a/breakage.csv");
  EXPECT_GT(std::count(breakage.begin(), breakage.end(), '\n'), 1) << "the scene should break grains";
  int files = 0;
  for (auto& e : fs::recursive_directory_iterator(d + "/a")) {
    if (!e.is_regular_file()) continue;
    std::string rel = fs::relative(e.path(), d + "/a").string();
    std::string a = slurp(e.path().string()), b = slurp(d + "/b/" + rel);
    if (rel == "run.json") {
      a = strip_volatile(a);
      b = strip_volatile(b);
    }
    EXPECT_EQ(a, b) << rel;
    ++files;
  }
  EXPECT_EQ(files, 9);  // history, breakage, run.json, 3 x (grains, contacts)
}

// timing.phases_seconds splits wall_seconds: no phase counted twice (other >= 0), the
// solve as timing.solve_seconds, the Newton stage within it.
TEST(Determinism, RunJsonSaysWhereTheWallTimeWent) {
  std::string d = temp_dir();
  RunOptions o;
  o.scene = write_file(d, "det.toml", scene_text());
  o.out = d + "/a";
  const int rc = run_command(o);
  ASSERT_TRUE(rc == 0 || rc == 3);
  const Json meta = Json::parse(slurp(d + "/a/run.json"));
  const Json& tm = meta.at("timing");
  const Json& ph = tm.at("phases_seconds");
  std::vector<std::string> keys;
  double sum = 0;
  for (const auto& [k, v] : ph.items()) {
    keys.push_back(k);
    EXPECT_GE(v.get<double>(), 0.0) << k;
    sum += v.get<double>();
  }
  EXPECT_EQ(keys, (std::vector<std::string>{"setup", "detection", "solve", "integration",
                                            "stress", "fragmentation", "output", "other"}));
  EXPECT_NEAR(sum, meta.at("wall_seconds").get<double>(), 1e-9);
  EXPECT_EQ(ph.at("solve").get<double>(), tm.at("solve_seconds").get<double>());
  EXPECT_GE(ph.at("solve").get<double>(), tm.at("newton_seconds").get<double>());
  for (const char* k : {"detection", "solve", "stress", "fragmentation", "output"})
    EXPECT_GT(ph.at(k).get<double>(), 0.0) << k << ": the run detects, solves, breaks and writes";
}

// Newton's cold try run ahead on a second thread (engine.reference.cold_try_after) gives
// the same bits as run in turn: oedometer32's first 3 ms with the sweeps capped at 40, so
// that Newton restarts cold on dozens of steps.
TEST(Determinism, ColdTryAheadChangesNoBit) {
  if (thread_budget() < 2) GTEST_SKIP() << "one CPU: the try runs in turn";
  const std::string d = temp_dir();
  RunOptions o;
  o.scene = "scenes/oedometer32.toml";
  o.sets = {"duration=0.003", "snapshot_times=[0.002]", "engine.reference.max_iterations=40"};
  o.out = d + "/off";
  o.sets.push_back("engine.reference.cold_try_after=0");
  ASSERT_EQ(run_command(o), 0);
  o.sets.back() = "engine.reference.cold_try_after=10";
  o.out = d + "/ahead";
  ASSERT_EQ(run_command(o), 0);
  const Json off = Json::parse(slurp(d + "/off/run.json"));
  const Json ahead = Json::parse(slurp(d + "/ahead/run.json"));
  EXPECT_EQ(off.at("timing").at("cold_tries_ahead").at("started").get<long>(), 0);
  EXPECT_GT(ahead.at("timing").at("cold_tries_ahead").at("used").get<long>(), 10)
      << "the scene should restart Newton cold on many steps";
  EXPECT_GT(ahead.at("stats").at("newton").at("steps").get<long>(), 100);
  for (const char* f : {"history.csv", "breakage.csv", "snapshots/0.002000.grains.csv",
                        "snapshots/0.002000.contacts.csv"})
    EXPECT_EQ(slurp(d + "/off/" + f), slurp(d + "/ahead/" + f)) << f;
  auto strip = [](Json j) {
    for (const char* k : {"wall_seconds", "started", "timing", "overrides"}) j.erase(k);
    j.at("parameters").erase("cold_try_after");
    return j.dump(2);
  };
  EXPECT_EQ(strip(off), strip(ahead));
}
