// Benchmark of the local SLAM on a laser log (grid/log_slam.hpp, `vergence grid slam`): scans per
// second on a 361-beam laser at 5 Hz in a block world (tests/support/block_world_log.hpp), at the
// resolutions a user picks. Issue 19's goal: at least 50× real time at 5 Hz (250 scans/s) on one
// core. The counter real_time_factor is scans/s over the log's 5 Hz.
#include <benchmark/benchmark.h>

#include "block_world_log.hpp"
#include "vergence/grid/log_slam.hpp"

namespace {

using namespace vergence::grid;

void BM_LogSlam(benchmark::State& state) {
  static const LaserLog log = testing::block_world_log(3, 300);
  LogSlamOptions o;
  o.mapper.resolution_m = static_cast<double>(state.range(0)) / 100.0;
  std::size_t scans = 0;
  for (auto _ : state) {
    const LogSlamResult r = run_log_slam(log, o);
    scans += r.scans;
    benchmark::DoNotOptimize(r.trajectory.back().pose.x);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(scans));
  state.counters["scans_per_s"] =
      benchmark::Counter(static_cast<double>(scans), benchmark::Counter::kIsRate);
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(scans) / 5.0, benchmark::Counter::kIsRate);
  state.counters["cells_per_side"] =
      static_cast<double>(sized_for(log, o.mapper, o.max_map_m).width_cells);
}
BENCHMARK(BM_LogSlam)->Arg(5)->Arg(10)->Arg(25)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
