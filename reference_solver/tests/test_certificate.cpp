// The certificate of infeasibility: a disc (or two side by side) squeezed between the floor
// and a velocity-driven piston has no solution, and the LP's ray proves it (checked in
// double precision); under a pressure-driven piston, or free-standing, there is none.
// The W-form on a dumped step says the same, and local-solve exits 4 on a proven jam.
#include <gtest/gtest.h>

#include <cmath>

#include "certificate.hpp"
#include "fc2d.hpp"
#include "local_solve.hpp"
#include "helpers.hpp"
#include "run.hpp"
#include "step_problem.hpp"

using namespace dem2d;
using namespace dem2d_test;

namespace {

std::string squeeze(const std::string& control, const std::string& x, const std::string& y,
                    const std::string& r, double width) {
  return "name = \"squeeze\"\nthickness = 0.01\ngravity = [0.0, -9.81]\nduration = 0.0005\n"
         "output_interval = 0.0001\n[material]\ndensity = 1000.0\nfriction = 0.2\n[box]\n"
         "width = " + std::to_string(width) + "\n[piston]\ny0 = 0.01\n" + control +
         "\n[grains]\nx = [" + x + "]\ny = [" + y + "]\nradius = [" + r + "]\n";
}
const std::string kVelocity = "control = \"velocity\"\nvelocity = 0.5";
const std::string kPressure = "control = \"pressure\"\nmass = 0.01\npressure0 = 1.0e4\npressure_rate = 0.0";

Certificate certify(StepProblem& p) {
  return normal_infeasibility(p.contacts(), p.metric.free.data(), p.nbodies());
}

}  // namespace

TEST(Certificate, DiscSqueezedByTheVelocityPistonIsInfeasible) {
  auto p = capture_step(squeeze(kVelocity, "0.01", "0.005", "0.005", 0.02), {}, 0, 10);
  const Certificate c = certify(*p);
  EXPECT_TRUE(c.lp_optimal);
  EXPECT_TRUE(c.infeasible) << c.summary;
  ASSERT_EQ(c.y.size(), p->contacts().size());
  // The ray: equal weights on the floor and piston contacts; q.y = -v/2 (gaps are 0).
  EXPECT_LT(c.power, -0.2);
  EXPECT_NEAR(c.power, -0.25, 1e-9);
  EXPECT_LE(c.equilibrium_error, 1e-15);
  EXPECT_NE(c.summary.find("verified"), std::string::npos);
}

TEST(Certificate, TwoDiscsSideBySideSqueezedAreInfeasible) {
  auto p = capture_step(squeeze(kVelocity, "0.005, 0.015", "0.005, 0.005", "0.005, 0.005", 0.02),
                        {}, 0, 10);
  EXPECT_GE(p->contacts().size(), 5u);  // floor x2, piston x2, walls, the pair
  const Certificate c = certify(*p);
  EXPECT_TRUE(c.infeasible) << c.summary;
  EXPECT_LT(c.power, -0.2);
  EXPECT_LE(c.equilibrium_error, 1e-14);
  double sum = 0;
  for (double v : c.y) {
    EXPECT_GE(v, 0.0);
    sum += v;
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

TEST(Certificate, DiscUnderAPressurePistonHasNone) {
  auto p = capture_step(squeeze(kPressure, "0.01", "0.005", "0.005", 0.02), {}, 0, 10);
  ASSERT_EQ(p->contacts().size(), 2u);
  const Certificate c = certify(*p);
  EXPECT_FALSE(c.infeasible) << c.summary;
}

TEST(Certificate, FreeStandingColumnHasNone) {
  auto p = capture_step(slurp("scenes/verification/column.toml"), {}, 0, 10);
  const Certificate c = certify(*p);
  EXPECT_FALSE(c.infeasible) << c.summary;
}

TEST(Certificate, DumpedJamInWFormAndLocalSolveExit4) {
  std::string d = temp_dir();
  RunOptions o;
  o.scene = write_file(d, "jam.toml", squeeze(kVelocity, "0.01", "0.005", "0.005", 0.02));
  o.out = d + "/out";
  o.dump_steps = {1};
  o.dump_dir = d;
  EXPECT_EQ(run_command(o), 3);
  const Certificate c = normal_infeasibility(read_fc2d(d + "/step1.fc2d.dat"));
  EXPECT_TRUE(c.infeasible) << c.summary;
  EXPECT_LE(c.equilibrium_error, 1e-15);
  EXPECT_EQ(local_solve_command({d + "/step1.fc2d.dat", "--max-iterations", "100", "--newton",
                                 "--certificate"}), 4);
  // A well-posed dump: no certificate, the solve converges, exit 0.
  RunOptions oc;
  oc.scene = "scenes/verification/column.toml";
  oc.out = d + "/col";
  oc.dump_steps = {5};
  oc.dump_dir = d;
  EXPECT_EQ(run_command(oc), 0);
  EXPECT_FALSE(normal_infeasibility(read_fc2d(d + "/step5.fc2d.dat")).infeasible);
  EXPECT_EQ(local_solve_command({d + "/step5.fc2d.dat", "--newton", "--certificate"}), 0);
}
