// Statistical tests on synthetic scenes with ground truth (no vision): Monte Carlo NEES and NIS
// inside their chi^2 bounds, the known-landmark out-and-back run, and the §V-A experiment.
// Seeds are fixed, so each test is deterministic.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "test_support.hpp"
#include "vergence/slam/filter.hpp"
#include "vergence/slam/lookahead.hpp"
#include "vergence/slam/motion_model.hpp"
#include "vergence/slam/selection.hpp"

namespace vergence::slam {
namespace {

using testing::averaged_chi2_bounds;
using testing::Bounds;
using testing::gaussian3;
using testing::gaussian3_cov;
using testing::noisy_measurement;

constexpr double kPi = std::numbers::pi;

TEST(Chi2, QuantilesMatchTables) {
  EXPECT_NEAR(testing::chi2_quantile(1, 0.95), 3.841459, 1e-5);
  EXPECT_NEAR(testing::chi2_quantile(3, 0.99), 11.344867, 1e-5);
  EXPECT_NEAR(testing::chi2_quantile(3, 0.025), 0.215795, 1e-5);
  EXPECT_NEAR(testing::chi2_quantile(150, 0.975), 185.800447, 1e-5);
  EXPECT_NEAR(testing::chi2_quantile(150, 0.025), 117.984515, 1e-5);
}

// The filter's estimate error of the robot, heading wrapped.
Vec3 pose_error(const PoseVector& truth, const PoseVector& est) {
  Vec3 e = truth - est;
  e(kPosePhi) = wrap_angle(e(kPosePhi));
  return e;
}

double nees(const Vec3& e, const Mat3& P) {
  return e.dot(P.ldlt().solve(e));
}

// One robot in a world of point features, the filter following it. Each step: a noisy control,
// prediction with the nominal one, new features initialised when they come into view, and one
// measurement of the visible feature with the largest V_S (§V-A).
struct SyntheticRun {
  IdealisedHeadModel head;
  BicycleMotionModel bike;
  std::vector<Vec3> world;  // true features
  std::vector<std::optional<FeatureId>> mapped;
  std::vector<std::optional<std::size_t>> truth_of_slot;
  PoseVector true_pose;
  Filter filter;
  std::mt19937_64 rng;

  SyntheticRun(std::vector<Vec3> features, const Mat3& P0, std::uint64_t seed,
               const std::vector<std::size_t>& known = {}, HeadOptions head_options = {})
      : head(head_options),
        world(std::move(features)),
        mapped(world.size()),
        filter(PoseVector::Zero(), P0, no_gate()),
        rng(seed) {
    true_pose = gaussian3_cov(rng, P0);
    for (std::size_t k : known)
      mapped[k] = filter.add_known_feature(world[k]);
  }

  static constexpr double kMaxInitRange_m = 3.5;

  static FilterOptions no_gate() {
    FilterOptions o;
    o.gate_chi2 = 0.0;  // no truncation of the NIS distribution
    return o;
  }

  // Returns the NIS of the measurement made (or nullopt if nothing was visible).
  std::optional<double> step(const BicycleControl& nominal) {
    const Eigen::Vector2d sigma = bike.control_noise(nominal).diagonal().cwiseSqrt();
    std::normal_distribution<double> n(0.0, 1.0);
    BicycleControl actual = nominal;
    actual.speed_mps += sigma(0) * n(rng);
    actual.steering_rad += sigma(1) * n(rng);
    true_pose = bike.apply(true_pose, actual);
    filter.predict(bike.step(filter.pose(), nominal));
    initialise_new();
    const std::optional<FeatureId> id = select_feature(filter, head);
    if (!id) return std::nullopt;
    const std::size_t t = truth_index(*id);
    const UpdateResult r =
        filter.update(*id, head, noisy_measurement(head, true_pose, world[t], rng));
    return r.nis;
  }

  void initialise_new() {
    for (std::size_t k = 0; k < world.size(); ++k) {
      if (mapped[k] || head.visibility(true_pose, world[k], nullptr) != kVisible) continue;
      // Features are initialised only near enough for the vergence to give a usable depth
      // (sigma_depth = sigma_gamma 2 r^2 / I, 0.3 m at 3.5 m): farther away the inverse model
      // is too non-linear for a Gaussian, and the map upkeep would not pick them.
      if (head.head_vector(true_pose, world[k]).norm() > kMaxInitRange_m) continue;
      mapped[k] = filter.add_feature(head, noisy_measurement(head, true_pose, world[k], rng));
    }
  }

  std::size_t truth_index(FeatureId id) const {
    for (std::size_t k = 0; k < world.size(); ++k) {
      if (mapped[k] == id) return k;
    }
    ADD_FAILURE() << "no truth for feature " << id;
    return 0;
  }

  Vec3 error() const { return pose_error(true_pose, filter.pose()); }
  double robot_nees() const { return nees(error(), filter.pose_covariance()); }
};

// Features on two rings around (cx, cz): inside and outside a circular path of radius r_path.
std::vector<Vec3> rings_of_features(double cx, double cz, double r_path, int per_ring,
                                    std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> height(0.7, 1.9), jitter(-0.15, 0.15);
  std::vector<Vec3> f;
  for (const double r : {r_path - 1.2, r_path + 1.5}) {
    for (int k = 0; k < per_ring; ++k) {
      const double a = 2.0 * kPi * (k + 0.5 * (r > r_path)) / per_ring + jitter(rng);
      const double rr = r + jitter(rng);
      f.emplace_back(cx + rr * std::sin(a), height(rng), cz + rr * std::cos(a));
    }
  }
  return f;
}

struct Summary {
  double mean = 0.0;             // time average of the ensemble averages
  double fraction_inside = 0.0;  // share of time steps whose ensemble average is inside
};

Summary summarise(const std::vector<double>& ensemble_avg, Bounds b) {
  Summary s;
  int inside = 0;
  for (double v : ensemble_avg) {
    s.mean += v;
    inside += (v >= b.lo && v <= b.hi) ? 1 : 0;
  }
  s.mean /= static_cast<double>(ensemble_avg.size());
  s.fraction_inside = static_cast<double>(inside) / static_cast<double>(ensemble_avg.size());
  return s;
}

// Average robot NEES and measurement NIS over 50 runs. At each time step the ensemble average
// of M independent chi^2(d) values is chi^2(M d) / M; its 95 % bounds also bound the time
// average of those averages (averaging correlated values cannot widen the spread).
TEST(Consistency, MonteCarloRobotNeesAndNisInsideTheirChi2Bounds) {
  constexpr int kRuns = 50;
  constexpr int kSteps = 80;
  // One loop of a circle of radius R = L / tan(s) to the left, centre (R, 0).
  const BicycleControl u{0.25, 0.2, 0.5};
  const double R = BicycleOptions{}.wheelbase_m / std::tan(u.steering_rad);
  const std::vector<Vec3> world = rings_of_features(R, 0.0, R, 10, 99);
  // The map upkeep (issue 9) would add features when the old ones are seen from too far off
  // their first viewpoint; this scene has no upkeep, so the matchability limits are relaxed
  // to keep features in view. The joint limits stay.
  HeadOptions wide;
  wide.max_length_ratio = 10.0;
  wide.max_view_angle_rad = kPi;
  const Mat3 P0 = Vec3(1e-4, 1e-4, 1e-5).asDiagonal();
  std::vector<double> nees_sum(kSteps, 0.0), nis_sum(kSteps, 0.0);
  std::vector<int> nis_count(kSteps, 0);
  for (int run = 0; run < kRuns; ++run) {
    SyntheticRun r(world, P0, 1000 + static_cast<std::uint64_t>(run), {}, wide);
    r.initialise_new();
    for (int t = 0; t < kSteps; ++t) {
      const std::optional<double> nis = r.step(u);
      if (nis) {
        nis_sum[static_cast<std::size_t>(t)] += *nis;
        ++nis_count[static_cast<std::size_t>(t)];
      }
      nees_sum[static_cast<std::size_t>(t)] += r.robot_nees();
    }
  }
  std::vector<double> nees_avg, nis_avg;
  for (int t = 0; t < kSteps; ++t) {
    nees_avg.push_back(nees_sum[static_cast<std::size_t>(t)] / kRuns);
    ASSERT_EQ(nis_count[static_cast<std::size_t>(t)], kRuns) << "a run had nothing to measure";
    nis_avg.push_back(nis_sum[static_cast<std::size_t>(t)] / kRuns);
  }
  const Bounds b = averaged_chi2_bounds(3, kRuns);
  const Summary sn = summarise(nees_avg, b);
  const Summary si = summarise(nis_avg, b);
  RecordProperty("nees_mean", std::to_string(sn.mean));
  RecordProperty("nis_mean", std::to_string(si.mean));
  EXPECT_GE(sn.mean, b.lo);
  EXPECT_LE(sn.mean, b.hi);
  EXPECT_GE(si.mean, b.lo);
  EXPECT_LE(si.mean, b.hi);
  // Each step's NIS average is inside with probability 0.95 if the filter is consistent. The
  // per-step robot NEES drifts upwards over the loop (from ~2.8 to ~3.9 here): the known
  // inconsistency of EKF SLAM, whose Jacobians are evaluated at changing estimates (Huang,
  // Mourikis & Roumeliotis); it is reported in docs/slam.md, and the time average stays inside.
  EXPECT_GE(si.fraction_inside, 0.85) << "NIS bounds [" << b.lo << ", " << b.hi << "]";
  EXPECT_GE(sn.fraction_inside, 0.5) << "NEES bounds [" << b.lo << ", " << b.hi << "]";
  std::cout << "[ stats    ] NEES mean " << sn.mean << " (" << 100 * sn.fraction_inside
            << " % of steps inside), NIS mean " << si.mean << " (" << 100 * si.fraction_inside
            << " % inside), bounds [" << b.lo << ", " << b.hi << "]\n";
}

// Out 6 m along a corridor, a U-turn of radius 1 m, and back along the parallel leg towards
// the start. A known landmark (zero covariance) between the legs near the start anchors the map:
// on the way back, measuring it again brings the robot's world-frame error down, whatever drift
// built up on the way.
TEST(Consistency, KnownLandmarkBoundsTheWorldFrameErrorOnTheWayBack) {
  constexpr int kRuns = 50;
  constexpr double kTurnRadius = 1.0;
  std::vector<Vec3> world = {{kTurnRadius, 1.1, 1.5}};  // the known landmark, index 0
  for (int k = 0; k < 7; ++k) {
    world.emplace_back(k % 2 == 0 ? 2.0 * kTurnRadius + 1.5 : -1.5, 0.8 + 0.15 * k, 1.0 + 1.2 * k);
  }
  const Mat3 P0 = Vec3(1e-6, 1e-6, 1e-7).asDiagonal();
  const double v = 0.3;
  const double s_turn = std::atan(BicycleOptions{}.wheelbase_m / kTurnRadius);
  std::vector<BicycleControl> plan;
  for (int k = 0; k < 40; ++k)
    plan.push_back({v, 0.0, 0.5});  // out, 6 m
  for (int k = 0; k < 20; ++k) {
    plan.push_back({v, s_turn, kPi * kTurnRadius / (20 * v)});  // half circle to the left
  }
  for (int k = 0; k < 26; ++k)
    plan.push_back({v, 0.0, 0.5});  // back, 3.9 m
  const std::size_t far_step = 39;
  std::vector<double> sq_err(plan.size(), 0.0), nees_sum(plan.size(), 0.0);
  std::vector<double> sigma_pos(plan.size(), 0.0);
  int known_measured_on_return = 0;
  for (int run = 0; run < kRuns; ++run) {
    SyntheticRun r(world, P0, 5000 + static_cast<std::uint64_t>(run), {0});
    r.initialise_new();
    for (std::size_t t = 0; t < plan.size(); ++t) {
      const auto before = r.filter.record(*r.mapped[0]).attempts;
      r.step(plan[t]);
      if (t > 60 && r.filter.record(*r.mapped[0]).attempts > before) ++known_measured_on_return;
      const Vec3 e = r.error();
      sq_err[t] += e.head<2>().squaredNorm();
      nees_sum[t] += r.robot_nees();
      sigma_pos[t] += std::sqrt(r.filter.pose_covariance().topLeftCorner<2, 2>().trace());
    }
    EXPECT_EQ(r.filter.feature_position(*r.mapped[0]), world[0]);
  }
  ASSERT_GT(known_measured_on_return, kRuns) << "the known landmark was hardly measured again";
  auto rms = [&](std::size_t t) { return std::sqrt(sq_err[t] / kRuns); };
  const std::size_t end = plan.size() - 1;
  std::cout << "[ stats    ] position RMS error: far end " << rms(far_step) << " m, back "
            << rms(end) << " m; mean sigma far " << sigma_pos[far_step] / kRuns << " m, back "
            << sigma_pos[end] / kRuns << " m\n";
  // Bounded: back at the start the error is well below what it was at the far end, and the
  // filter knows it (its sigma shrank too and the NEES stays in bounds).
  EXPECT_LT(rms(end), 0.5 * rms(far_step));
  EXPECT_LT(sigma_pos[end], 0.5 * sigma_pos[far_step]);
  const Bounds b = averaged_chi2_bounds(3, kRuns);
  EXPECT_GE(nees_sum[end] / kRuns, b.lo);
  EXPECT_LE(nees_sum[end] / kRuns, b.hi);
  // And it stays bounded over the whole way back, never above the worst of the way out.
  double worst_out = 0.0, worst_back = 0.0;
  for (std::size_t t = 0; t <= far_step; ++t)
    worst_out = std::max(worst_out, rms(t));
  for (std::size_t t = 60; t <= end; ++t)
    worst_back = std::max(worst_back, rms(t));
  EXPECT_LE(worst_back, 1.5 * worst_out);
}

// §V-A on synthetic data: after tracking one feature for a long time while driving, the
// robot's uncertainty has grown in the directions that feature does not constrain. The
// feature with the largest V_S must then be the one whose measurement shrinks the robot
// covariance most.
TEST(Consistency, SelectionAfterLongTrackingPicksTheMostInformativeFeature) {
  const IdealisedHeadModel head;
  const BicycleMotionModel bike;
  const double H = head.options().head_height_m;
  const std::vector<Vec3> world = {{0.0, H + 0.3, 3.5},   // straight ahead: tracked
                                   {2.4, H - 0.4, 2.2},   // left
                                   {-2.6, H + 0.2, 2.6},  // right
                                   {0.4, H + 0.5, 3.4},   // nearly along the tracked one
                                   {-1.5, H - 0.6, 3.0}};
  std::mt19937_64 rng(21);
  FilterOptions no_gate;
  no_gate.gate_chi2 = 0.0;
  Filter f({0, 0, 0}, Mat3::Zero(), no_gate);
  PoseVector truth(0, 0, 0);
  std::vector<FeatureId> ids;
  // Map-building while standing: each feature initialised and fixated a few times.
  for (const Vec3& y : world) {
    ids.push_back(f.add_feature(head, noisy_measurement(head, truth, y, rng)));
    for (int k = 0; k < 5; ++k)
      f.update(ids.back(), head, noisy_measurement(head, truth, y, rng));
  }
  for (int t = 0; t < 30; ++t) {  // 1.2 m straight ahead, 15 s
    const BicycleControl u{0.08, 0.0, 0.5};
    truth = bike.apply(truth, u);
    f.predict(bike.step(f.pose(), u));
    ASSERT_TRUE(f.update(ids[0], head, noisy_measurement(head, truth, world[0], rng)).accepted);
  }
  const std::vector<FeatureScore> scores = score_features(f, head);
  Lookahead la;
  struct Candidate {
    std::size_t k;
    double volume, det_ratio, position_trace_ratio;
  };
  std::vector<Candidate> c;
  const double det_now = f.pose_covariance().determinant();
  const double pos_now = f.pose_covariance().topLeftCorner<2, 2>().trace();
  for (std::size_t k = 1; k < ids.size(); ++k) {
    if (scores[k].visibility != kVisible) continue;
    const FeatureId one[] = {ids[k]};
    la.reset(f, one);
    la.update(ids[k], head);  // what one measurement of feature k would do to P_rr
    const Mat3 after = la.pose_covariance();
    c.push_back({k, scores[k].volume, after.determinant() / det_now,
                 after.topLeftCorner<2, 2>().trace() / pos_now});
    std::cout << "[ stats    ] feature " << k << ": V_S " << c.back().volume
              << ", det P_rr after/before " << c.back().det_ratio
              << ", position variance after/before " << c.back().position_trace_ratio << "\n";
  }
  ASSERT_GE(c.size(), 3u);
  auto by = [&](auto key) {
    std::vector<std::size_t> order;
    std::vector<Candidate> sorted = c;
    std::sort(sorted.begin(), sorted.end(),
              [&](const Candidate& a, const Candidate& b) { return key(a) < key(b); });
    for (const Candidate& x : sorted)
      order.push_back(x.k);
    return order;
  };
  const auto vs_desc = by([](const Candidate& x) { return -x.volume; });
  // The feature with the largest V_S shrinks P_rr most (by volume and by position variance),
  // and the order of V_S is the order of how much each shrinks the position variance.
  EXPECT_EQ(vs_desc.front(), by([](const Candidate& x) { return x.det_ratio; }).front());
  EXPECT_EQ(vs_desc, by([](const Candidate& x) { return x.position_trace_ratio; }));
  double max_vs = 0.0;
  for (const Candidate& x : c)
    max_vs = std::max(max_vs, x.volume);
  // The tracked feature itself is not worth measuring again.
  EXPECT_LT(scores[0].volume, max_vs);
}

}  // namespace
}  // namespace vergence::slam
