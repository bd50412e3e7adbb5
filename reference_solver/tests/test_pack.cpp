// The packing generator: seeded and reproducible, at rest, no overlap, inside the box,
// and its output passes the scene validator.
#include <gtest/gtest.h>

#include <cmath>

#include "grains_csv.hpp"
#include "helpers.hpp"
#include "pack.hpp"

using namespace dem2d;
using namespace dem2d_test;

namespace {
std::string pack(const std::string& dir, const std::string& name, unsigned seed) {
  const std::string out = dir + "/" + name;
  EXPECT_EQ(pack_command({"--n", "12", "--radius", "0.005", "--width", "0.03", "--seed",
                          std::to_string(seed), "--out", out, "--quiet"}), 0);
  return out;
}
}  // namespace

TEST(Pack, ReproducibleAtRestAndValid) {
  std::string d = temp_dir();
  const std::string a = pack(d, "a.csv", 3), b = pack(d, "b.csv", 3), c = pack(d, "c.csv", 4);
  // Identical but for the command line (which names the output file).
  auto body = [](const std::string& text) {
    const size_t p = text.find("# command:"), e = text.find('\n', p);
    return text.substr(0, p) + text.substr(e);
  };
  EXPECT_EQ(body(slurp(a)), body(slurp(b)));
  EXPECT_NE(body(slurp(a)), body(slurp(c)));
  GrainsCsv g = read_grains_csv(a);
  ASSERT_EQ(g.x.size(), 12u);
  double top = 0;
  for (size_t i = 0; i < g.x.size(); ++i) top = std::max(top, g.y[i] + g.radius[i]);
  // Settled: 12 discs of 10 mm in a 30 mm box stand at most 4 to 5 layers high.
  EXPECT_LT(top, 0.05);
  const std::string scene = write_file(d, "s.toml",
      "name = \"p\"\nthickness = 0.01\nduration = 0.001\noutput_interval = 0.001\n"
      "[material]\ndensity = 1000.0\nfriction = 0.2\n[box]\nwidth = 0.03\n"
      "[grains]\nfile = \"a.csv\"\n");
  EXPECT_EQ(scene_error(scene), "");
  // The validator tolerates 1e-9; the generator promises 1e-12.
  size_t i, j;
  double over;
  EXPECT_FALSE(first_overlap(g.x, g.y, g.radius, 1e-12, i, j, over));
}

TEST(Pack, SeatingCompactsThePacking) {
  // --seat-pressure: the settled packing under a pressure piston until at rest, then
  // lifted off. The seated pile stands no higher than the one settled by gravity alone,
  // and it is as valid (no overlap).
  std::string d = temp_dir();
  const std::string loose = pack(d, "loose.csv", 3), seated = d + "/seated.csv";
  EXPECT_EQ(pack_command({"--n", "12", "--radius", "0.005", "--width", "0.03", "--seed", "3",
                          "--seat-pressure", "5e4", "--out", seated, "--quiet"}), 0);
  EXPECT_NE(slurp(seated).find("# 2b. seated under a pressure piston of 50000.0 Pa"),
            std::string::npos);
  auto top = [](const GrainsCsv& g) {
    double t = 0;
    for (size_t i = 0; i < g.x.size(); ++i) t = std::max(t, g.y[i] + g.radius[i]);
    return t;
  };
  const GrainsCsv a = read_grains_csv(loose), b = read_grains_csv(seated);
  EXPECT_LE(top(b), top(a) + 1e-9);
  size_t i, j;
  double over;
  EXPECT_FALSE(first_overlap(b.x, b.y, b.radius, 1e-12, i, j, over));
}

TEST(Pack, RadiiFileGivesThoseRadii) {
  std::string d = temp_dir();
  const std::string radii = write_file(d, "r.txt", "# two sizes\nradius\n0.006\n0.006\n0.003\n0.003\n"
                                                 "0.003\n0.003\n0.003\n0.003\n");
  const std::string out = d + "/p.csv";
  ASSERT_EQ(pack_command({"--radii", radii, "--width", "0.03", "--seed", "2", "--out", out,
                          "--quiet"}), 0);
  GrainsCsv g = read_grains_csv(out);
  ASSERT_EQ(g.x.size(), 8u);
  int big = 0, small = 0;
  for (double r : g.radius) {
    big += std::abs(r - 0.006) < 1e-9;
    small += std::abs(r - 0.003) < 1e-9;
  }
  EXPECT_EQ(big, 2);
  EXPECT_EQ(small, 6);
  EXPECT_EQ(pack_command({"--radii", d + "/missing.txt", "--width", "0.03", "--out", out,
                          "--quiet"}), 2);
  const std::string bad = write_file(d, "bad.txt", "radius\n0.003\n-1\n");
  EXPECT_EQ(pack_command({"--radii", bad, "--width", "0.03", "--out", out, "--quiet"}), 2);
}
