// Benchmarks of vergence::slam against the number of features N (10 ... 800):
//   BM_SlamPredict/N    one prediction (robot block and robot-feature cross-covariances)
//   BM_SlamUpdate/N     one (alpha, e, gamma) update: three sequential scalar rank-1 updates
//   BM_NaiveUpdate/N    the same update done densely: K = P H^T S^-1, P <- (I - K H) P
//   BM_LookaheadCandidate/N  scoring one fixation candidate: reset, 5 x (predict + update),
//                            max V_S over the visible features
// bytes_per_second of BM_SlamUpdate counts the traffic the update must make: each scalar
// update reads and writes the n x n matrix P once (n = 3 + 3N, 8-byte doubles), three times.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <vector>

#include "vergence/slam/filter.hpp"
#include "vergence/slam/head_model.hpp"
#include "vergence/slam/lookahead.hpp"
#include "vergence/slam/motion_model.hpp"

namespace {

using namespace vergence::slam;

// A map of n features spread in front of the robot, with dense correlations (predictions
// between the initialisations correlate every feature with the robot and so with each other).
struct BenchMap {
  IdealisedHeadModel head;
  BicycleMotionModel bike;
  Filter filter;
  std::vector<FeatureId> ids;
  std::vector<Vec3> z;

  static FilterOptions options(std::size_t n) {
    FilterOptions o;
    o.gate_chi2 = 0.0;
    o.initial_feature_capacity = n;
    return o;
  }

  explicit BenchMap(std::size_t n)
      : filter(PoseVector::Zero(), Mat3(Vec3(1e-4, 1e-4, 1e-5).asDiagonal()), options(n)) {
    for (std::size_t k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / static_cast<double>(n);
      const Vec3 m(-1.2 + 2.4 * t, 0.3 * std::sin(7.0 * t), 0.02 + 0.05 * t);
      ids.push_back(filter.add_feature(head, m));
      z.push_back(m);
      if (k % 4 == 0) filter.predict(bike.step(filter.pose(), {0.05, 0.1, 0.1}));
    }
  }
};

void BM_SlamPredict(benchmark::State& state) {
  BenchMap map(static_cast<std::size_t>(state.range(0)));
  const MotionStep step = map.bike.step(map.filter.pose(), {0.1, 0.05, 0.05});
  for (auto _ : state) {
    map.filter.predict(step);
    benchmark::ClobberMemory();
  }
  state.SetComplexityN(state.range(0));
}

void BM_SlamUpdate(benchmark::State& state) {
  const auto n_features = static_cast<std::size_t>(state.range(0));
  BenchMap map(n_features);
  std::size_t k = 0;
  for (auto _ : state) {
    const UpdateResult r = map.filter.update(map.ids[k], map.head, map.z[k]);
    benchmark::DoNotOptimize(r.nis);
    k = (k + 1) % n_features;
  }
  const double n = static_cast<double>(map.filter.state_size());
  state.SetBytesProcessed(
      static_cast<std::int64_t>(static_cast<double>(state.iterations()) * 3.0 * 2.0 * n * n * 8.0));
  state.counters["P_bytes"] = n * n * 8.0;
  state.SetComplexityN(state.range(0));
}

void BM_NaiveUpdate(benchmark::State& state) {
  const auto n_features = static_cast<std::size_t>(state.range(0));
  BenchMap map(n_features);
  Eigen::VectorXd x = map.filter.state();
  Eigen::MatrixXd P = map.filter.covariance();
  const Eigen::Index n = P.rows();
  const Eigen::Matrix3d R = map.head.noise_variance().asDiagonal();
  std::size_t k = 0;
  for (auto _ : state) {
    const Eigen::Index o = 3 + 3 * static_cast<Eigen::Index>(k);
    const MeasurementPrediction mp = map.head.predict(x.head<3>(), x.segment<3>(o));
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, n);
    H.leftCols<3>() = mp.H_pose;
    H.middleCols<3>(o) = mp.H_feature;
    const Eigen::Matrix3d S = H * P * H.transpose() + R;
    const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
    x += K * map.head.innovation(map.z[k], mp.h);
    P = (Eigen::MatrixXd::Identity(n, n) - K * H) * P;
    benchmark::DoNotOptimize(P.data());
    k = (k + 1) % n_features;
  }
  state.SetComplexityN(state.range(0));
}

void BM_LookaheadCandidate(benchmark::State& state) {
  const auto n_features = static_cast<std::size_t>(state.range(0));
  BenchMap map(n_features);
  std::vector<MotionStep> steps;
  PoseVector p = map.filter.pose();
  for (int i = 0; i < 5; ++i) {
    steps.push_back(map.bike.step(p, {0.1, 0.05, 0.2}));
    p = steps.back().pose;
  }
  Lookahead la;
  std::size_t k = 0;
  for (auto _ : state) {
    const FeatureId active[] = {map.ids[k]};
    la.reset(map.filter, active);
    for (const MotionStep& s : steps) {
      la.predict(s);
      la.update(map.ids[k], map.head);
    }
    benchmark::DoNotOptimize(la.max_volume(map.head, 3.0).volume);
    k = (k + 1) % n_features;
  }
  state.SetComplexityN(state.range(0));
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int n : {10, 50, 100, 200, 400, 800})
    b->Arg(n);
}

BENCHMARK(BM_SlamPredict)->Apply(sizes)->Complexity(benchmark::oN);
BENCHMARK(BM_SlamUpdate)->Apply(sizes)->Complexity(benchmark::oNSquared);
BENCHMARK(BM_NaiveUpdate)->Apply(sizes)->Unit(benchmark::kMillisecond)->Complexity();
BENCHMARK(BM_LookaheadCandidate)->Apply(sizes)->Complexity(benchmark::oN);

}  // namespace

BENCHMARK_MAIN();
