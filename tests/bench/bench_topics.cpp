// What publishing costs the pipeline thread (issue 17: a sink must never slow the pipeline):
//  - BM_PublishUnwanted: a topic no sink wants (the cost of asking);
//  - BM_PublishInlineCollector: /slam/step into report::RunCollector, as every `vergence run`;
//  - BM_PublishQueued/N: /slam/step into a queued sink whose thread does nothing, N the queue's
//    bound (the publisher only appends; when the sink falls behind the oldest are dropped).
// Measured, never asserted.
#include <benchmark/benchmark.h>

#include <memory>

#include "vergence/report/collector.hpp"
#include "vergence/topics/bus.hpp"
#include "vergence/topics/names.hpp"

namespace {

namespace topics = vergence::topics;

topics::ActiveStep step(double t) {
  topics::ActiveStep s;
  s.header.stamp = topics::Time::from_seconds(t);
  s.estimate = {0.1, t, 0.01};
  s.truth = {0.1, t, 0.0};
  s.has_fixation = true;
  s.fixated_id = 3;
  s.visible_ids = {1, 2, 3, 4, 5, 6, 7, 8};
  s.visible_volumes = {1e-4, 2e-4, 3e-4, 4e-4, 5e-4, 6e-4, 7e-4, 8e-4};
  return s;
}

class Discard final : public topics::Sink {
 public:
  std::string name() const override { return "discard"; }
  void receive(const topics::Message&) override {}
};

void BM_PublishUnwanted(benchmark::State& state) {
  topics::Bus bus;
  bus.attach_inline(std::make_shared<vergence::report::RunCollector>());
  for (auto _ : state)
    benchmark::DoNotOptimize(bus.wanted(topics::topic::kLeftImage));
}
BENCHMARK(BM_PublishUnwanted);

void BM_PublishInlineCollector(benchmark::State& state) {
  topics::Bus bus;
  bus.attach_inline(std::make_shared<vergence::report::RunCollector>());
  double t = 0.0;
  for (auto _ : state) {
    bus.publish(topics::topic::kSlamStep, step(t));
    t += 0.05;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PublishInlineCollector);

void BM_PublishQueued(benchmark::State& state) {
  topics::Bus bus;
  bus.attach_queued(std::make_shared<Discard>(), static_cast<std::size_t>(state.range(0)));
  double t = 0.0;
  for (auto _ : state) {
    bus.publish(topics::topic::kSlamStep, step(t));
    t += 0.05;
  }
  bus.close();
  state.counters["dropped"] = static_cast<double>(bus.stats().front().dropped);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PublishQueued)->Arg(16)->Arg(1024);

}  // namespace

BENCHMARK_MAIN();
