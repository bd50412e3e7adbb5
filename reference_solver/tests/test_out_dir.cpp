// Claiming --out (out_dir.hpp) and the overlap check's bounded grid (issue 14).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "grains_csv.hpp"
#include "helpers.hpp"
#include "out_dir.hpp"

using namespace dem2d;
namespace fs = std::filesystem;

namespace {
void touch(const fs::path& p) { std::ofstream(p) << "x\n"; }
}  // namespace

TEST(OutDir, RunFoldersAreThoseARunWrites) {
  fs::path d = dem2d_test::temp_dir();
  EXPECT_TRUE(is_run_folder(d.string()));  // empty
  fs::create_directories(d / "snapshots");
  touch(d / "run.json");
  touch(d / "history.csv");
  touch(d / "snapshots" / "0.000000.grains.csv");
  EXPECT_TRUE(is_run_folder(d.string()));
  touch(d / "snapshots" / "notes.txt");
  EXPECT_FALSE(is_run_folder(d.string()));
  fs::remove(d / "snapshots" / "notes.txt");
  touch(d / "thesis.tex");
  EXPECT_FALSE(is_run_folder(d.string()));
  EXPECT_FALSE(is_run_folder((d / "run.json").string()));
}

TEST(OutDir, AForeignFolderIsRefusedAndUntouched) {
  fs::path d = dem2d_test::temp_dir();
  touch(d / "mine.txt");
  EXPECT_THROW(OutClaim c(d.string()), OutRefused);
  EXPECT_TRUE(fs::exists(d / "mine.txt"));
  EXPECT_FALSE(fs::exists(d.string() + ".lock"));
  EXPECT_FALSE(fs::exists(d.string() + ".partial"));
}

TEST(OutDir, TheLockKeepsASecondClaimOut) {
  fs::path d = fs::path(dem2d_test::temp_dir()) / "r";
  {
    OutClaim a(d.string());
    EXPECT_TRUE(fs::is_directory(d.string() + ".partial/snapshots"));
    try {
      OutClaim b(d.string());
      FAIL() << "second claim accepted";
    } catch (const OutRefused& e) {
      EXPECT_NE(std::string(e.what()).find("another run is writing into it"), std::string::npos);
    }
  }
  EXPECT_FALSE(fs::exists(d.string() + ".lock"));
  OutClaim c(d.string());  // released: claimable again
}

TEST(OutDir, APreviousRunIsRemovedWhenClaimed) {
  fs::path d = fs::path(dem2d_test::temp_dir()) / "r";
  fs::create_directories(d);
  touch(d / "run.json");
  OutClaim c(d.string());
  EXPECT_FALSE(fs::exists(d));
}

TEST(OverlapGrid, TwoGrainsFarApartNeedFewCells) {
  std::vector<double> x = {0.02, 1e6, 1e300}, y = {0.005, 1e6, -1e300}, r = {0.005, 0.005, 0.005};
  size_t i = 0, j = 0;
  double over = 0;
  EXPECT_FALSE(first_overlap(x, y, r, 1e-9, i, j, over));  // no bad_alloc
  x = {0.0, 0.009, 1e6};
  y = {0.0, 0.0, 1e6};
  EXPECT_TRUE(first_overlap(x, y, r, 1e-9, i, j, over));
  EXPECT_EQ(i, 0u);
  EXPECT_EQ(j, 1u);
}
