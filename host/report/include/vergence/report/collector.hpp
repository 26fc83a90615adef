// The sink behind a run's own outputs: it reads the active-vision pipeline's stream (/run/info,
// /slam/step, /slam/features, /run/summary) and keeps the RunRecord that report.hpp turns into
// metrics.json, the TUM files, map.yaml and report.html. Attach it inline (topics::Bus::
// attach_inline): it must see every message, in order, for the outputs to be complete and the
// same on every run of a seed. It also derives the numbers that judge a run against its truth
// as it goes (the error at the far end of the run, the closest approach to each obstacle).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "vergence/report/record.hpp"
#include "vergence/topics/bus.hpp"

namespace vergence::report {

class RunCollector final : public topics::Sink {
 public:
  std::string name() const override { return "run outputs"; }
  bool wants(std::string_view topic) const override;
  void receive(const topics::Message& message) override;

  const RunRecord& record() const { return record_; }
  RunRecord take() { return std::move(record_); }

 private:
  void on_step(const topics::ActiveStep& m);
  void on_features(const topics::FeatureMap& m);
  void on_summary(const topics::RunSummary& m);
  double far_end_rms_error() const;

  RunRecord record_;
  std::vector<topics::NamedPoint2> obstacles_;
  // Per obstacle label: the closest approach of the true robot and the side it passed on.
  std::map<std::string, std::pair<double, double>> closest_;
  double far_reach_ = 0.0;
  double far_error_ = std::numeric_limits<double>::quiet_NaN();
};

// The RunRecord's feature and map types from the stream's.
FeatureSnapshot to_feature_snapshot(const topics::Feature& f);

}  // namespace vergence::report
