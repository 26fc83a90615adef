// The writer of a run's outputs: metrics on hand-built records, and every file read back.
#include "vergence/report/report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_support.hpp"  // tests/host/slam: the chi^2 reference

namespace vergence::report {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// The exact chi^2 quantile, independently of the report's Wilson-Hilferty approximation: the
// slam tests' reference (bisection on the regularised incomplete gamma function).
double chi2_quantile_exact(double p, double dof) {
  return slam::testing::chi2_quantile(dof, p);
}

// ---------------------------------------------------------------------------------------------
// Records

StepRecord step(double t, common::GroundPose truth, common::GroundPose estimate,
                const Eigen::Matrix3d& cov) {
  StepRecord s;
  s.t_s = t;
  s.truth = truth;
  s.estimate = estimate;
  s.pose_covariance = cov;
  return s;
}

FeatureSnapshot feature(std::uint32_t id, std::string label, std::string kind,
                        Eigen::Vector3d position, bool with_truth) {
  FeatureSnapshot f;
  f.id = id;
  f.label = std::move(label);
  f.kind = std::move(kind);
  f.position = position;
  f.covariance << 0.04, 0.001, 0.002, 0.001, 0.01, 0.003, 0.002, 0.003, 0.09;
  f.covariance *= 1.0 + 0.1 * id;
  if (with_truth) f.truth = position + Eigen::Vector3d(0.05, -0.01, 0.1);
  f.attempts = 10 + id;
  f.successes = 7 + id;
  return f;
}

// A plausible run: 300 steps along z with a slight turn, two features visible alternately, one
// known landmark, a zero covariance at the start (as in the paper), snapshots, waypoints and an
// outline.
RunRecord sample_run() {
  RunRecord run;
  run.scenario = "unit-sample";
  run.seed = 42;
  for (int i = 0; i < 300; ++i) {
    const double t = 0.1 * i;
    const common::GroundPose truth{0.002 * i, 0.01 * i, 0.001 * i};
    const common::GroundPose est{0.002 * i + 0.01, 0.01 * i - 0.02, 0.001 * i + 0.005};
    const Eigen::Matrix3d cov =
        i == 0 ? Eigen::Matrix3d::Zero()
               : Eigen::Matrix3d(Eigen::Vector3d(1e-3, 2e-3, 1e-4).asDiagonal());
    StepRecord s = step(t, truth, est, cov);
    const std::uint32_t fix = (i / 40) % 2 == 0 ? 1U : 2U;
    s.fixated = fix;
    s.measured = i % 7 != 0;
    s.volumes = {{1U, 1e-4 * (1 + i % 40)}, {2U, 2e-5 * (1 + (i + 20) % 40)}};
    if (i > 150) s.volumes.emplace_back(3U, 1e-6);
    run.steps.push_back(s);
  }
  run.final_map = {feature(1, "", "estimated", {0.5, 0.3, 2.0}, true),
                   feature(2, "A", "prior", {-0.7, 0.9, 3.1}, true),
                   feature(3, "door & <frame>", "known", {0.1, 1.2, 4.0}, false)};
  const std::pair<double, const char*> moments[] = {
      {0.0, "start"}, {15.0, "half way"}, {29.9, "end"}};
  for (const auto& [t, caption] : moments) {
    Snapshot snap;
    snap.t_s = t;
    snap.caption = caption;
    const auto i = static_cast<std::size_t>(t * 10 + 0.5);
    snap.truth = run.steps[i].truth;
    snap.estimate = run.steps[i].estimate;
    snap.pose_covariance = run.steps[i].pose_covariance;
    snap.features = run.final_map;
    run.snapshots.push_back(snap);
  }
  run.waypoints = {{0.0, 0.0}, {0.5, 3.0}, {0.0, 5.0}};
  run.scene_outline = {{1.5, -0.5, 1.5, 6.0}, {-1.5, -0.5, -1.5, 6.0}};
  run.features_initialised = 3;
  run.features_deleted = 1;
  run.measurements = 257;
  run.failed_measurements = 43;
  run.fixation_switches = 7;
  run.sim_time_s = 30.0;
  run.wall_time_s = 4.0;
  run.extra_metrics = {{"obstacle_bench_1_side", 1.0}, {"measurements", -5.0}};
  return run;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::size_t count(const std::string& haystack, const std::string& needle) {
  std::size_t n = 0;
  for (auto pos = haystack.find(needle); pos != std::string::npos;
       pos = haystack.find(needle, pos + needle.size())) {
    ++n;
  }
  return n;
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vergence-report-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

// ---------------------------------------------------------------------------------------------
// Metrics

TEST(WrapHeading, IntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_heading(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrap_heading(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_heading(-kPi), kPi);
  EXPECT_NEAR(wrap_heading(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_heading(2 * kPi - 0.1), -0.1, 1e-12);
  EXPECT_NEAR(wrap_heading(-2 * kPi + 0.1), 0.1, 1e-12);
}

TEST(Chi2, WilsonHilfertyMatchesTheExactQuantile) {
  // The reference itself against printed tables.
  EXPECT_NEAR(chi2_quantile_exact(0.975, 3), 9.348, 1e-3);
  EXPECT_NEAR(chi2_quantile_exact(0.975, 300), 349.874, 1e-3);
  for (const double dof : {3.0, 6.0, 30.0, 300.0, 3000.0}) {
    const double exact = chi2_quantile_exact(0.975, dof);
    const double wh = chi2_quantile_wilson_hilferty(0.975, dof);
    EXPECT_NEAR(wh / exact, 1.0, dof < 10 ? 3e-3 : 1e-4) << "dof " << dof;
  }
}

TEST(Metrics, NeesOfAKnownCase) {
  RunRecord run;
  // e = (0.1, 0, 0), P = diag(0.01, 0.01, 0.01): NEES 1.
  run.steps.push_back(
      step(0.0, {0.1, 0.0, 0.0}, {0.0, 0.0, 0.0}, Eigen::Matrix3d::Identity() * 0.01));
  const Metrics m = compute_metrics(run);
  EXPECT_EQ(m.nees_steps, 1U);
  EXPECT_NEAR(m.mean_robot_nees, 1.0, 1e-12);
  EXPECT_NEAR(m.robot_nees_bound_95, chi2_quantile_exact(0.975, 3), 0.03);
  EXPECT_EQ(m.robot_nees_inside_95, 1.0);  // 1 <= chi2inv(0.95, 3) = 7.81
  EXPECT_NEAR(m.final_position_error_m, 0.1, 1e-12);
  EXPECT_NEAR(m.max_position_error_m, 0.1, 1e-12);
  EXPECT_NEAR(m.final_heading_error_rad, 0.0, 1e-12);
}

TEST(Metrics, SkipsZeroAndSingularCovariancesAndWrapsHeading) {
  RunRecord run;
  const Eigen::Matrix3d zero = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d singular = Eigen::Matrix3d::Identity();
  singular(2, 2) = 0.0;
  Eigen::Matrix3d tiny = Eigen::Matrix3d::Identity() * 1e-13;
  run.steps.push_back(step(0.0, {}, {}, zero));  // the paper starts with zero covariance
  run.steps.push_back(step(0.1, {0.3, 0.4, 0.0}, {}, singular));
  run.steps.push_back(step(0.2, {}, {}, tiny));
  // Heading error across the cut: truth 179 deg, estimate -179 deg -> -2 deg.
  const double deg = kPi / 180.0;
  const Eigen::Matrix3d p(Eigen::Vector3d(0.04, 0.09, 4 * deg * deg).asDiagonal());
  for (int i = 0; i < 100; ++i) {
    run.steps.push_back(step(0.3 + 0.1 * i, {0.2, 0.3, 179 * deg}, {0.0, 0.0, -179 * deg}, p));
  }
  const Metrics m = compute_metrics(run);
  EXPECT_EQ(m.nees_steps, 100U);
  // e = (0.2, 0.3, -2 deg): 0.04/0.04 + 0.09/0.09 + 4/4 = 3.
  EXPECT_NEAR(m.mean_robot_nees, 3.0, 1e-9);
  EXPECT_NEAR(m.final_heading_error_rad, 2 * deg, 1e-12);
  EXPECT_NEAR(m.final_position_error_m, std::hypot(0.2, 0.3), 1e-12);
  EXPECT_NEAR(m.max_position_error_m, 0.5, 1e-12);  // the singular step's (0.3, 0.4)
  // chi2inv(0.975, 300) / 100 = 3.4987 (independent reference above).
  EXPECT_NEAR(m.robot_nees_bound_95, chi2_quantile_exact(0.975, 300) / 100, 1e-4);
  EXPECT_NEAR(m.robot_nees_bound_95, 3.4987, 1e-3);
  EXPECT_EQ(m.robot_nees_inside_95, 1.0);  // every NEES is 3
}

TEST(Metrics, TheShareOfStepsInsideTheSingleStepBound) {
  RunRecord run;
  const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() * 0.01;
  // NEES 1 (e = 0.1 m) on 15 steps, 16 (e = 0.4 m) on 5: 75 % inside 7.81.
  for (int i = 0; i < 20; ++i)
    run.steps.push_back(step(0.1 * i, {i < 15 ? 0.1 : 0.4, 0.0, 0.0}, {}, p));
  const Metrics m = compute_metrics(run);
  EXPECT_DOUBLE_EQ(m.robot_nees_inside_95, 0.75);
  EXPECT_NEAR(chi2_quantile_exact(0.95, 3), 7.8147, 1e-3);
}

TEST(Metrics, CountersTimesAndEmptyRecord) {
  const RunRecord run = sample_run();
  const Metrics m = compute_metrics(run);
  EXPECT_EQ(m.features_initialised, 3U);
  EXPECT_EQ(m.features_deleted, 1U);
  EXPECT_EQ(m.measurements, 257U);
  EXPECT_EQ(m.fixation_switches, 7U);
  EXPECT_EQ(m.nees_steps, 299U);
  EXPECT_DOUBLE_EQ(m.real_time_factor, 7.5);
  ASSERT_EQ(m.extra.size(), 2U);

  const Metrics e = compute_metrics(RunRecord{});
  EXPECT_EQ(e.nees_steps, 0U);
  EXPECT_TRUE(std::isnan(e.mean_robot_nees));
  EXPECT_TRUE(std::isnan(e.robot_nees_bound_95));
  EXPECT_TRUE(std::isnan(e.robot_nees_inside_95));
  EXPECT_TRUE(std::isnan(e.final_position_error_m));
  EXPECT_DOUBLE_EQ(e.real_time_factor, 0.0);  // wall time 0
}

// ---------------------------------------------------------------------------------------------
// Files

TEST_F(TempDir, TumRoundTrip) {
  RunRecord run;
  run.steps.push_back(step(0.0, {0.0, 0.0, 0.0}, {0.01, -0.02, 0.0}, Eigen::Matrix3d::Zero()));
  run.steps.push_back(
      step(1.25, {1.5, 2.25, kPi / 2}, {1.4, 2.2, kPi / 2 + 2 * kPi}, Eigen::Matrix3d::Zero()));
  run.steps.push_back(step(2.5, {-0.123456789012, 7.0, -kPi}, {0, 0, 0}, Eigen::Matrix3d::Zero()));
  const fs::path gt = dir_ / "gt.tum";
  const fs::path est = dir_ / "est.tum";
  write_tum(run, true, gt);
  write_tum(run, false, est);

  auto parse = [](const fs::path& p) {
    std::vector<std::vector<double>> rows;
    std::ifstream in(p);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ls(line);
      std::vector<double> row;
      double v = 0;
      while (ls >> v)
        row.push_back(v);
      EXPECT_TRUE(ls.eof()) << line;
      rows.push_back(row);
    }
    return rows;
  };
  const auto g = parse(gt);
  ASSERT_EQ(g.size(), 3U);
  for (const auto& r : g)
    ASSERT_EQ(r.size(), 8U);
  EXPECT_DOUBLE_EQ(g[1][0], 1.25);
  EXPECT_DOUBLE_EQ(g[1][1], 1.5);
  EXPECT_DOUBLE_EQ(g[1][2], 0.0);
  EXPECT_DOUBLE_EQ(g[1][3], 2.25);
  // phi = pi/2 about +y: q = (0, sin(pi/4), 0, cos(pi/4)).
  EXPECT_DOUBLE_EQ(g[1][4], 0.0);
  EXPECT_NEAR(g[1][5], std::sqrt(0.5), 1e-9);
  EXPECT_DOUBLE_EQ(g[1][6], 0.0);
  EXPECT_NEAR(g[1][7], std::sqrt(0.5), 1e-9);
  // 9 significant digits.
  EXPECT_NEAR(g[2][1], -0.123456789, 1e-12);
  // -pi wraps to pi: q = (0, 1, 0, ~0).
  EXPECT_NEAR(g[2][5], 1.0, 1e-9);
  EXPECT_NEAR(g[2][7], 0.0, 1e-9);
  for (const auto& r : g) {
    EXPECT_NEAR(r[4] * r[4] + r[5] * r[5] + r[6] * r[6] + r[7] * r[7], 1.0, 1e-8);
  }
  const auto e = parse(est);
  ASSERT_EQ(e.size(), 3U);
  EXPECT_DOUBLE_EQ(e[0][1], 0.01);
  EXPECT_DOUBLE_EQ(e[0][3], -0.02);
  // pi/2 + 2 pi is the same rotation, written with qw >= 0.
  EXPECT_NEAR(e[1][5], std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(e[1][7], std::sqrt(0.5), 1e-9);
}

TEST_F(TempDir, MapYamlParsesBackWithTheSameNumbers) {
  const RunRecord run = sample_run();
  const fs::path file = dir_ / "map.yaml";
  write_map_yaml(run, file);
  const YAML::Node root = YAML::LoadFile(file.string());
  EXPECT_EQ(root["scenario"].as<std::string>(), "unit-sample");
  EXPECT_EQ(root["seed"].as<std::uint64_t>(), 42U);
  const YAML::Node features = root["features"];
  ASSERT_TRUE(features.IsSequence());
  ASSERT_EQ(features.size(), run.final_map.size());
  for (std::size_t k = 0; k < run.final_map.size(); ++k) {
    const FeatureSnapshot& f = run.final_map[k];
    const YAML::Node n = features[k];
    EXPECT_EQ(n["id"].as<std::uint32_t>(), f.id);
    EXPECT_EQ(n["label"].as<std::string>(), f.label);
    EXPECT_EQ(n["kind"].as<std::string>(), f.kind);
    EXPECT_EQ(n["attempts"].as<std::uint32_t>(), f.attempts);
    EXPECT_EQ(n["successes"].as<std::uint32_t>(), f.successes);
    ASSERT_EQ(n["position"].size(), 3U);
    ASSERT_EQ(n["covariance"].size(), 3U);
    for (int i = 0; i < 3; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      EXPECT_EQ(n["position"][ui].as<double>(), f.position(i));  // exact round trip
      ASSERT_EQ(n["covariance"][ui].size(), 3U);
      for (int j = 0; j < 3; ++j) {
        EXPECT_EQ(n["covariance"][ui][static_cast<std::size_t>(j)].as<double>(),
                  f.covariance(i, j));
      }
    }
    ASSERT_EQ(static_cast<bool>(n["truth"]), f.truth.has_value());
    if (f.truth) {
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(n["truth"][static_cast<std::size_t>(i)].as<double>(), (*f.truth)(i));
      }
    }
  }
}

TEST_F(TempDir, MapYamlOfAnEmptyMapAndNonFiniteNumbers) {
  RunRecord run;
  write_map_yaml(run, dir_ / "empty.yaml");
  const YAML::Node empty = YAML::LoadFile((dir_ / "empty.yaml").string());
  ASSERT_TRUE(empty["features"].IsSequence());
  EXPECT_EQ(empty["features"].size(), 0U);

  FeatureSnapshot f;
  f.id = 9;
  f.label = "true";  // must stay a string
  f.position = {std::numeric_limits<double>::quiet_NaN(), 1.0, 2.0};
  f.covariance(0, 0) = std::numeric_limits<double>::infinity();
  run.final_map.push_back(f);
  write_map_yaml(run, dir_ / "odd.yaml");
  const YAML::Node odd = YAML::LoadFile((dir_ / "odd.yaml").string());
  EXPECT_EQ(odd["features"][0]["label"].as<std::string>(), "true");
  EXPECT_TRUE(std::isnan(odd["features"][0]["position"][0].as<double>()));
  EXPECT_TRUE(std::isinf(odd["features"][0]["covariance"][0][0].as<double>()));
}

TEST_F(TempDir, MetricsJsonHasEveryKey) {
  const RunRecord run = sample_run();
  const Metrics m = compute_metrics(run);
  const fs::path file = dir_ / "metrics.json";
  write_metrics_json(m, run, file);
  std::ifstream in(file);
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* key : {"scenario", "seed", "final_position_error_m", "final_heading_error_rad",
                          "max_position_error_m", "mean_robot_nees", "robot_nees_bound_95",
                          "robot_nees_inside_95", "nees_steps", "features_initialised",
                          "features_deleted", "measurements", "fixation_switches", "sim_time_s",
                          "wall_time_s", "real_time_factor", "obstacle_bench_1_side", "extra"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["scenario"], "unit-sample");
  EXPECT_EQ(j["seed"].get<std::uint64_t>(), 42U);
  EXPECT_DOUBLE_EQ(j["mean_robot_nees"].get<double>(), m.mean_robot_nees);
  EXPECT_DOUBLE_EQ(j["robot_nees_bound_95"].get<double>(), m.robot_nees_bound_95);
  EXPECT_EQ(j["nees_steps"].get<std::uint64_t>(), 299U);
  EXPECT_EQ(j["measurements"].get<std::uint64_t>(), 257U);  // the standard key wins
  EXPECT_DOUBLE_EQ(j["extra"]["measurements"].get<double>(), -5.0);
  EXPECT_DOUBLE_EQ(j["obstacle_bench_1_side"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["real_time_factor"].get<double>(), 7.5);
}

// How a run ended early: not at all (false and null), or by a signal and a lost head controller.
TEST_F(TempDir, MetricsJsonSaysHowTheRunEnded) {
  RunRecord run = sample_run();
  write_metrics_json(compute_metrics(run), run, dir_ / "plain.json");
  std::ifstream plain_file(dir_ / "plain.json");
  const nlohmann::json plain = nlohmann::json::parse(plain_file);
  EXPECT_EQ(plain["interrupted"], false);
  EXPECT_TRUE(plain["interrupted_by"].is_null());
  EXPECT_EQ(plain["head_link_lost"], false);
  EXPECT_TRUE(plain["head_link_lost_at_s"].is_null());
  run.interrupted_by = "SIGTERM";
  run.head_link_lost_at_s = 3.25;
  write_metrics_json(compute_metrics(run), run, dir_ / "ended.json");
  std::ifstream ended_file(dir_ / "ended.json");
  const nlohmann::json ended = nlohmann::json::parse(ended_file);
  EXPECT_EQ(ended["interrupted"], true);
  EXPECT_EQ(ended["interrupted_by"], "SIGTERM");
  EXPECT_EQ(ended["head_link_lost"], true);
  EXPECT_DOUBLE_EQ(ended["head_link_lost_at_s"].get<double>(), 3.25);
}

TEST_F(TempDir, MetricsJsonOfAnEmptyRecordUsesNull) {
  const RunRecord run;
  write_metrics_json(compute_metrics(run), run, dir_ / "metrics.json");
  const std::string text = read_all(dir_ / "metrics.json");
  EXPECT_EQ(lower(text).find("nan"), std::string::npos);
  EXPECT_EQ(lower(text).find("inf"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_TRUE(j["mean_robot_nees"].is_null());
  EXPECT_TRUE(j["final_position_error_m"].is_null());
  EXPECT_EQ(j["nees_steps"].get<int>(), 0);
  EXPECT_EQ(j["real_time_factor"].get<double>(), 0.0);
}

void expect_clean_html(const std::string& html) {
  const std::string l = lower(html);
  EXPECT_EQ(l.find("nan"), std::string::npos);
  EXPECT_EQ(l.find("inf"), std::string::npos);
  // Self-contained: no scripts, no external resources.
  EXPECT_EQ(l.find("<script"), std::string::npos);
  EXPECT_EQ(l.find("href="), std::string::npos);
  EXPECT_EQ(l.find("src="), std::string::npos);
  EXPECT_EQ(count(l, "<svg"), count(l, "</svg>"));
}

TEST_F(TempDir, ReportHtmlHasTheFigures) {
  RunRecord run = sample_run();  // starts with a zero covariance
  write_run_outputs(run, dir_ / "out");
  for (const char* f :
       {"metrics.json", "trajectory_est.tum", "trajectory_gt.tum", "map.yaml", "report.html"}) {
    EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / f)) << f;
  }
  const std::string html = read_all(dir_ / "out" / "report.html");
  expect_clean_html(html);
  // 3 top views + V_S + timeline + errors.
  EXPECT_EQ(count(html, "<svg"), 6U);
  EXPECT_EQ(count(html, "class=\"top-view\""), 3U);
  EXPECT_EQ(count(html, "class=\"vs-trace\""), 3U);  // one per feature id
  EXPECT_NE(html.find("class=\"fix-measured\""), std::string::npos);
  EXPECT_NE(html.find("class=\"fix-failed\""), std::string::npos);
  EXPECT_NE(html.find("class=\"feature known\""), std::string::npos);
  EXPECT_NE(html.find("class=\"ellipse\""), std::string::npos);
  EXPECT_NE(html.find("class=\"truth\""), std::string::npos);
  EXPECT_NE(html.find("+x to the LEFT"), std::string::npos);
  EXPECT_NE(html.find("door &amp; &lt;frame&gt;"), std::string::npos);  // escaped label
  EXPECT_EQ(html.find("<frame>"), std::string::npos);
  EXPECT_NE(html.find("mean_robot_nees"), std::string::npos);
  EXPECT_NE(html.find("obstacle_bench_1_side"), std::string::npos);
}

TEST_F(TempDir, ReportHtmlOfAnEmptyRecord) {
  const RunRecord run;
  write_run_outputs(run, dir_ / "empty");
  const std::string html = read_all(dir_ / "empty" / "report.html");
  expect_clean_html(html);
  EXPECT_EQ(count(html, "<svg"), 3U);  // V_S, timeline, errors; no top view
  EXPECT_EQ(read_all(dir_ / "empty" / "trajectory_gt.tum"), "# t x y z qx qy qz qw\n");
  const nlohmann::json j = nlohmann::json::parse(read_all(dir_ / "empty" / "metrics.json"));
  EXPECT_TRUE(j["max_position_error_m"].is_null());
}

TEST_F(TempDir, ReportHtmlOfADegenerateRecord) {
  // One step, every covariance zero, a NaN estimate at a second step, negative and NaN V_S.
  RunRecord run;
  run.steps.push_back(step(5.0, {}, {}, Eigen::Matrix3d::Zero()));
  StepRecord bad = step(5.0, {1, 1, 1}, {std::nan(""), 0, std::nan("")}, Eigen::Matrix3d::Zero());
  bad.pose_covariance(0, 0) = std::numeric_limits<double>::infinity();
  bad.volumes = {{4U, -1.0}, {5U, std::nan("")}, {6U, 0.5}};
  bad.fixated = 6U;
  run.steps.push_back(bad);
  FeatureSnapshot f;
  f.id = 4;
  f.covariance(0, 0) = -1.0;  // not a covariance
  run.final_map.push_back(f);
  const Metrics m = compute_metrics(run);
  EXPECT_EQ(m.nees_steps, 0U);
  EXPECT_TRUE(std::isnan(m.max_position_error_m));
  write_run_outputs(run, dir_ / "degenerate");
  expect_clean_html(read_all(dir_ / "degenerate" / "report.html"));
  const std::string tum = read_all(dir_ / "degenerate" / "trajectory_est.tum");
  EXPECT_EQ(count(tum, "\n"), 2U);  // header and the finite step
  EXPECT_EQ(lower(tum).find("nan"), std::string::npos);
}

TEST_F(TempDir, LongRunsAreDecimated) {
  RunRecord run;
  for (int i = 0; i < 20000; ++i) {
    StepRecord s = step(0.01 * i, {0.0, 0.001 * i, 0.0}, {0.001, 0.001 * i, 0.01},
                        Eigen::Matrix3d::Identity() * 1e-4);
    s.volumes = {{1U, 1e-3 + 1e-7 * i}};
    s.fixated = 1U;
    s.measured = true;
    run.steps.push_back(s);
  }
  Snapshot snap;
  snap.t_s = 200.0;
  run.snapshots.push_back(snap);
  write_report_html(compute_metrics(run), run, dir_ / "long.html");
  const std::string html = read_all(dir_ / "long.html");
  expect_clean_html(html);
  // Each path or polyline carries at most 2000 points.
  for (std::size_t pos = html.find(" d=\""); pos != std::string::npos;
       pos = html.find(" d=\"", pos + 1)) {
    const std::string d = html.substr(pos + 4, html.find('"', pos + 4) - pos - 4);
    EXPECT_LE(count(d, "L") + count(d, "M"), 2000U);
  }
  for (std::size_t pos = html.find("<polyline points=\""); pos != std::string::npos;
       pos = html.find("<polyline points=\"", pos + 1)) {
    const std::string pts = html.substr(pos + 18, html.find('"', pos + 18) - pos - 18);
    EXPECT_LE(count(pts, ","), 2000U);
  }
  EXPECT_LT(html.size(), 600'000U);
}

// Runs f and returns the message of the std::runtime_error it throws ("" if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

TEST_F(TempDir, UnwritableDirectoryThrowsNamingThePath) {
  const RunRecord run = sample_run();
  const Metrics m = compute_metrics(run);
  // A regular file where a directory should be: fails for root too.
  const fs::path file = dir_ / "not-a-dir";
  std::ofstream(file) << "x";
  const fs::path below = file / "out";
  EXPECT_NE(error_of([&] { write_run_outputs(run, below); }).find(below.string()),
            std::string::npos);
  for (const char* name :
       {"metrics.json", "trajectory_est.tum", "trajectory_gt.tum", "map.yaml", "report.html"}) {
    const fs::path target = file / name;
    std::string what;
    if (std::string(name) == "metrics.json") {
      what = error_of([&] { write_metrics_json(m, run, target); });
    } else if (std::string(name) == "map.yaml") {
      what = error_of([&] { write_map_yaml(run, target); });
    } else if (std::string(name) == "report.html") {
      what = error_of([&] { write_report_html(m, run, target); });
    } else {
      what = error_of([&] { write_tum(run, std::string(name) == "trajectory_gt.tum", target); });
    }
    EXPECT_NE(what.find(target.string()), std::string::npos) << name << ": " << what;
  }
  // A directory without write permission (root ignores permissions).
  if (::geteuid() != 0) {
    const fs::path locked = dir_ / "locked";
    fs::create_directories(locked);
    fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_NE(
        error_of([&] { write_run_outputs(run, locked); }).find((locked / "metrics.json").string()),
        std::string::npos);
    fs::permissions(locked, fs::perms::owner_all);
  }
}

TEST_F(TempDir, WriteFailureIsDetected) {
  // /dev/full opens but every write fails.
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const RunRecord run = sample_run();
  const std::string what =
      error_of([&] { write_report_html(compute_metrics(run), run, "/dev/full"); });
  EXPECT_NE(what.find("/dev/full"), std::string::npos) << what;
}

}  // namespace
}  // namespace vergence::report
