// `vergence merge` as a user runs it (issue #10): two map_server maps written by the test with a
// known relative pose, the JSON output parsed and checked against it; bad input files give a
// clear error and a nonzero exit.
#include "vergence/grid/map_io.hpp"
#include "vergence/grid/world2d.hpp"

#include "cli_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#ifdef VERGENCE_EXE
namespace vergence::app {
namespace {

namespace fs = std::filesystem;

using testing::CliResult;

class MergeCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vergence-merge-cli-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliResult merge(const std::string& args) const {
    return testing::run_cli(VERGENCE_EXE, "merge " + args, dir_);
  }

  fs::path dir_;
};

TEST_F(MergeCli, RecoversAKnownTransformAndPrintsItAsJson) {
  // Two vehicles' maps of one block world; B's map frame is at a known pose in A's.
  const grid::MergeCase c = grid::make_merge_case(3);
  grid::save_map(c.a, dir_ / "a.yaml");
  grid::save_map(c.b, dir_ / "b.yaml");
  // A GPS-like prior: 8 m and 10° off the truth.
  const grid::Pose2 prior{c.truth_b_in_a.x + 6.0, c.truth_b_in_a.y - 5.3,
                          c.truth_b_in_a.theta + 10.0 * std::numbers::pi / 180.0};
  std::ostringstream init;
  init.precision(10);
  init << prior.x << "," << prior.y << "," << prior.theta;
  const CliResult r =
      merge((dir_ / "a.yaml").string() + " " + (dir_ / "b.yaml").string() +
            " --init=" + init.str() + " --json --out " + (dir_ / "merged.yaml").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // one object, nothing else
  for (const char* k : {"x", "y", "theta", "score", "time_s"})
    ASSERT_TRUE(j.contains(k) && j[k].is_number()) << k << " in " << r.out;
  const double cell = c.a.resolution_m();
  EXPECT_NEAR(j["x"].get<double>(), c.truth_b_in_a.x, 2 * cell);
  EXPECT_NEAR(j["y"].get<double>(), c.truth_b_in_a.y, 2 * cell);
  EXPECT_NEAR(j["theta"].get<double>(), c.truth_b_in_a.theta, std::numbers::pi / 180.0);
  // The robust objective by default (its plateau, B off A, is 0), and the paper's score at the
  // result above the paper's plateau (0.5): a real overlap.
  EXPECT_EQ(j["objective"], "robust");
  EXPECT_GT(j["score"].get<double>(), 0.0);
  EXPECT_GT(j["paper_score"].get<double>(), 0.5);
  EXPECT_GE(j["time_s"].get<double>(), 0.0);
  // The paper's objective on request: its score is the paper's.
  const CliResult paper = merge((dir_ / "a.yaml").string() + " " + (dir_ / "b.yaml").string() +
                                " --init=" + init.str() + " --json --objective paper");
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  const nlohmann::json p = nlohmann::json::parse(paper.out);
  EXPECT_EQ(p["objective"], "paper");
  EXPECT_EQ(p["score"], p["paper_score"]);
  EXPECT_NEAR(p["x"].get<double>(), c.truth_b_in_a.x, 2 * cell);
  // The merged map is a map_server map again, with the overlay beside it.
  const grid::OccupancyGrid merged = grid::load_map(dir_ / "merged.yaml");
  EXPECT_GE(merged.width(), c.a.width());
  EXPECT_TRUE(fs::exists(dir_ / "merged_overlay.png"));
}

TEST_F(MergeCli, PrintsTheTransformForAPersonWithoutJson) {
  const grid::MergeCase c = grid::make_merge_case(4);
  grid::save_map(c.a, dir_ / "a.yaml");
  grid::save_map(c.b, dir_ / "b.yaml");
  const CliResult r = merge((dir_ / "a.yaml").string() + " " + (dir_ / "b.yaml").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("pose of B in A: x = "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("score "), std::string::npos);
}

TEST_F(MergeCli, BadInputFilesAreClearErrorsWithANonzeroExit) {
  const grid::MergeCase c = grid::make_merge_case(5);
  grid::save_map(c.a, dir_ / "a.yaml");
  const std::string a = (dir_ / "a.yaml").string();
  // A file that does not exist.
  CliResult r = merge(a + " " + (dir_ / "missing.yaml").string() + " --json");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("missing.yaml"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  // A YAML whose image is not there.
  std::ofstream{dir_ / "noimage.yaml"} << "image: nothing.pgm\nresolution: 0.05\n"
                                          "origin: [0, 0, 0]\noccupied_thresh: 0.65\n"
                                          "free_thresh: 0.196\nnegate: 0\n";
  r = merge(a + " " + (dir_ / "noimage.yaml").string() + " --json");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("noimage.yaml"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing.pgm"), std::string::npos) << r.err;
  // A YAML with a bad resolution.
  std::ofstream{dir_ / "badres.yaml"} << "image: a.pgm\nresolution: -1\norigin: [0, 0, 0]\n";
  r = merge(a + " " + (dir_ / "badres.yaml").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("resolution"), std::string::npos) << r.err;
  // A bad prior.
  grid::save_map(c.b, dir_ / "b.yaml");
  r = merge(a + " " + (dir_ / "b.yaml").string() + " --init=1,2");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--init"), std::string::npos) << r.err;
}

TEST_F(MergeCli, AMergedMapTooLargeIsRefusedBeforeTheSearchNamingTheFiles) {
  // A huge resolution or a far origin of B: the merged map would not fit in an int a side. It
  // used to fail after the whole search ("width and height must be positive, got 0 x
  // -2147483648"), without a file name; now before it, with exit 2 and nothing on stdout.
  const grid::MergeCase c = grid::make_merge_case(6);
  grid::save_map(c.a, dir_ / "a.yaml");
  grid::save_map(c.b, dir_ / "b.yaml");
  const std::string a = (dir_ / "a.yaml").string();
  const std::string tail = "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  std::ofstream{dir_ / "coarse.yaml"} << "image: b.pgm\nresolution: 1e6\norigin: [0, 0, 0]\n"
                                      << tail;
  std::ofstream{dir_ / "far.yaml"} << "image: b.pgm\nresolution: 0.1\norigin: [1e12, -3e11, 0]\n"
                                   << tail;
  for (const char* b : {"coarse.yaml", "far.yaml"}) {
    SCOPED_TRACE(b);
    const CliResult r =
        merge(a + " " + (dir_ / b).string() + " --json --out " + (dir_ / "merged.yaml").string());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;  // refused before the search printed a pose
    EXPECT_NE(r.err.find(b), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("a.yaml"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("the merged map could be"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("2147483648"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "merged.yaml"));
  }
}

TEST_F(MergeCli, AMapBeyondTheCellLimitIsRefusedWithTheLimitAndTheFile) {
  // 5000 x 5000 cells (25 M; the limit is 2^24 = 16.8 M, docs/grid.md): refused at load, with
  // the file named and what to do, instead of gigabytes and a minute of merging.
  const grid::MergeCase c = grid::make_merge_case(7);
  grid::save_map(c.a, dir_ / "a.yaml");
  {
    std::ofstream pgm{dir_ / "big.pgm", std::ios::binary};
    pgm << "P5\n5000 5000\n255\n" << std::string(5000U * 5000U, '\xfe');
  }
  std::ofstream{dir_ / "big.yaml"} << "image: big.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
                                      "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  const CliResult r =
      merge((dir_ / "a.yaml").string() + " " + (dir_ / "big.yaml").string() + " --json");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("big.pgm"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at most 16777216"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("downsample"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace vergence::app
#endif
