// `vergence grid slam` as a user meets it: a small CARMEN log of a corridor written here (the
// ranges from the geometry), its outputs, and the logs it must refuse before anything is written.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>

#include "cli_support.hpp"

namespace vergence::app {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::run_cli;

// A robot driving 0.2 m a scan down a corridor 4 m wide (walls at y = ±2) that ends in a wall at
// x = 7 (always in sight: along bare parallel walls scan matching has nothing to hold on), with
// a FLASER of 181 beams over 180° and ODOM messages between the scans. Beams that
// reach nothing within 8 m read 8 m: the laser's maximum, free space.
std::string corridor_log(int scans, double t0 = 100.0, double dt = 0.2) {
  std::string out = "# CARMEN Logfile\n# a corridor written by grid_cli_test\n";
  char num[64];
  for (int i = 0; i < scans; ++i) {
    const double x = 0.2 * i;
    const double t = t0 + dt * i;
    std::snprintf(num, sizeof num, "ODOM %.3f 0 0 0.1 0 0 %.3f h %.3f\n", x, t - 0.05, t - 0.05);
    out += num;
    out += "FLASER 181";
    for (int b = 0; b < 181; ++b) {
      const double a = -std::numbers::pi / 2 + b * std::numbers::pi / 180.0;
      double r = 8.0;
      if (std::sin(a) > 1e-9) r = std::min(r, 2.0 / std::sin(a));
      if (std::sin(a) < -1e-9) r = std::min(r, -2.0 / std::sin(a));
      if (std::cos(a) > 1e-9) r = std::min(r, (7.0 - x) / std::cos(a));
      std::snprintf(num, sizeof num, " %.3f", r);
      out += num;
    }
    std::snprintf(num, sizeof num, " %.3f 0 0 %.3f 0 0 %.3f h %.3f\n", x, x, t, t);
    out += num;
  }
  return out;
}

struct GridCli : ::testing::Test {
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("grid-cli-" + std::to_string(::getpid()) + "-" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream{dir / name} << text;
    return dir / name;
  }
  CliResult slam(const std::string& args) const {
    return run_cli(VERGENCE_EXE, "grid slam " + args, dir);
  }
  fs::path dir;
};

TEST_F(GridCli, ALogBecomesAMapAPathPerScanMetricsAndAReport) {
  std::string text = corridor_log(20);
  text += "FLASER 181 1 2 x\n";  // a malformed line: skipped and said
  const fs::path log = write("corridor.log", text);
  const CliResult r = slam(log.string() + " --out " + (dir / "out").string() + " --progress");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("1 lines skipped"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("corridor.log:43: FLASER: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("20/20 scans"), std::string::npos) << "the progress bar: " << r.err;
  for (const char* f :
       {"map.yaml", "map.pgm", "trajectory.tum", "odometry.tum", "metrics.json", "report.html"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  // One pose per scan at the scan's own time, on the corridor's axis, 0.2 m apart.
  std::istringstream tum{testing::slurp(dir / "out" / "trajectory.tum")};
  int n = 0;
  for (std::string line; std::getline(tum, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in{line};
    double t = 0, x = 0, y = 0, z = 1;
    in >> t >> x >> y >> z;
    EXPECT_NEAR(t, 100.0 + 0.2 * n, 1e-6) << line;
    EXPECT_NEAR(x, 0.2 * n, 0.15) << line;
    EXPECT_NEAR(y, 0.0, 0.15) << line;
    EXPECT_EQ(z, 0.0);
    ++n;
  }
  EXPECT_EQ(n, 20);
  std::ifstream in{dir / "out" / "metrics.json"};
  const nlohmann::json m = nlohmann::json::parse(in);
  EXPECT_EQ(m["format"], "carmen");
  EXPECT_EQ(m["laser"], "FLASER");
  EXPECT_EQ(m["scans"].get<int>(), 20);
  EXPECT_EQ(m["skipped_lines"].get<int>(), 1);
  // The walls are in the map, and the corridor between them is free: the 8 m readings cleared
  // space, they did not put an obstacle at 8 m.
  const std::string pgm = testing::slurp(dir / "out" / "map.pgm");
  EXPECT_NE(pgm.find('\0'), std::string::npos) << "occupied cells (0) in the map";
}

TEST_F(GridCli, LogsThatCannotBeUsedAreRefusedBeforeAnythingIsWritten) {
  const struct {
    const char* name;
    std::string text;
    const char* expected;
  } cases[] = {
      {"odom.log", "ODOM 0 0 0 0 0 0 1.0 h 1.0\n", "odom.log: no laser messages"},
      {"back.log", corridor_log(3, 100.0, -0.2),
       "back.log: FLASER scan 1 at 99.800000 s is before the one before it (100.000000 s)"},
      {"text.txt", "hello world\n", "text.txt: neither an MCAP recording nor a CARMEN log"},
      {"bad.log", "FLASER 3 1 x 1 0 0 0 0 0 0 1.0 h 1.0\n",
       "bad.log: no FLASER scan parsed (all its lines were malformed: "},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path log = write(c.name, c.text);
    const CliResult r = slam(log.string() + " --out " + (dir / "out").string());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "map.yaml"));
  }
  const CliResult missing = slam((dir / "nowhere.log").string() + " --out " + dir.string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("nowhere.log: not a file"), std::string::npos) << missing.err;
}

TEST_F(GridCli, MergeLogsRefusesABadPriorAndABadLogByName) {
  const fs::path log = write("corridor.log", corridor_log(5));
  const fs::path bad = write("odom.log", "ODOM 0 0 0 0 0 0 1.0 h 1.0\n");
  const CliResult r = run_cli(VERGENCE_EXE,
                              "grid merge-logs " + log.string() + " " + log.string() + " --out " +
                                  (dir / "out").string() + " --init 1,2",
                              dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--init 1,2: expected X,Y,THETA"), std::string::npos) << r.err;
  const CliResult b = run_cli(
      VERGENCE_EXE,
      "grid merge-logs " + log.string() + " " + bad.string() + " --out " + (dir / "out").string(),
      dir);
  EXPECT_EQ(b.exit_code, 2) << b.err;
  EXPECT_NE(b.err.find("odom.log: no laser messages"), std::string::npos) << b.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "merged.yaml"));
}

}  // namespace
}  // namespace vergence::app
