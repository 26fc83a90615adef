// The two vehicles of two-vehicles-campus, in one process (each on its thread, DDS on loopback),
// each publishing onto a stream of its own: every topic of coop/vehicle_topics.hpp arrives, in
// its frame, its stamps never going back.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "vergence/coop/vehicle_topics.hpp"
#include "vergence/sim/campus.hpp"
#include "vergence/topics/names.hpp"

namespace vergence::sim {
namespace {

class Topics : public topics::Sink {
 public:
  std::string name() const override { return "topics"; }
  void receive(const topics::Message& m) override {
    std::lock_guard lock{mutex};
    auto& [count, last] = seen[m.topic];
    ++count;
    if (m.stamp.seconds() < last) backwards = true;
    last = m.stamp.seconds();
    if (const auto* g = m.get<topics::OccupancyGrid>(); g && m.topic.ends_with("/local_map"))
      map_frame = g->header.frame_id;
    if (const auto* v = m.get<topics::VehicleSummary>()) scans = v->scans;
    last_topic = m.topic;
    if (const auto* s = m.get<topics::LaserScan>()) scan_frame = s->header.frame_id;
  }
  std::mutex mutex;
  std::map<std::string, std::pair<int, double>> seen;
  bool backwards = false;
  std::string map_frame, scan_frame, last_topic;
  std::uint64_t scans = 0;
};

TEST(CampusStream, BothVehiclesPublishWhatTheySeeAndEstimate) {
  const std::filesystem::path config{VERGENCE_CONFIG_DIR};
  const std::string uri = "file://" + (config / "dds" / "cyclonedds-loopback.xml").string();
  ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  CampusScenario sc = load_campus_scenario(config / "scenarios" / "two-vehicles-campus.yaml");
  sc.duration_s = 2.0;  // four exchange periods
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / ("campus-stream-" + std::to_string(::getpid()));
  std::map<std::string, std::shared_ptr<Topics>> sinks;
  std::map<std::string, std::unique_ptr<topics::Bus>> buses;
  for (const std::string v : {"a", "b"}) {
    sinks[v] = std::make_shared<Topics>();
    buses[v] = std::make_unique<topics::Bus>();
    buses[v]->attach_queued(sinks[v], 100000);
  }
  std::map<std::string, std::string> errors;
  std::mutex errors_mutex;
  std::vector<std::thread> vehicles;
  for (const std::string v : {"a", "b"}) {
    vehicles.emplace_back([&, v] {
      CampusVehicleOptions o;
      o.out_dir = out;
      o.dds_domain = 1 + static_cast<std::uint32_t>(::getpid() % 200);
      o.topic_prefix = "stream_test_" + std::to_string(::getpid()) + "_";
      o.peer_timeout_s = 60.0;
      o.progress = false;
      o.bus = buses[v].get();
      try {
        run_campus_vehicle(sc, v, o);
      } catch (const std::exception& e) {
        std::lock_guard lock{errors_mutex};
        errors[v] = e.what();
      }
    });
  }
  for (auto& t : vehicles)
    t.join();
  for (const char* f : {"vehicle-a.json", "vehicle-a-local.yaml", "vehicle-b.json"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f << ": the files are a sink of the stream";
  std::filesystem::remove_all(out);
  for (const auto& [v, e] : errors)
    ADD_FAILURE() << "vehicle " << v << ": " << e;
  for (const std::string v : {"a", "b"}) {
    SCOPED_TRACE("vehicle " + v);
    buses[v]->close();
    const Topics& s = *sinks[v];
    const coop::VehicleNames n{v};
    EXPECT_FALSE(s.backwards);
    ASSERT_TRUE(s.seen.contains(n.scan));
    EXPECT_GE(s.seen.at(n.scan).first, 19) << "one scan every 0.1 s";
    EXPECT_EQ(s.seen.at(n.local_pose).first, s.seen.at(n.scan).first) << "a pose per scan";
    EXPECT_GE(s.seen.at(n.global_pose).first, 3) << "every exchange period";
    EXPECT_EQ(s.seen.at(n.moving_objects).first, s.seen.at(n.global_pose).first);
    EXPECT_EQ(s.seen.at(std::string{topics::topic::kTf}).first, s.seen.at(n.global_pose).first);
    EXPECT_GE(s.seen.at(n.local_map).first, 1) << "in the map periods";
    EXPECT_EQ(s.map_frame, n.local_map_frame);
    EXPECT_EQ(s.scan_frame, n.laser_frame);
    EXPECT_EQ(s.seen.at(n.step).first, s.seen.at(n.scan).first) << "a step per scan";
    ASSERT_TRUE(s.seen.contains(n.summary));
    EXPECT_EQ(s.seen.at(n.summary).first, 1);
    EXPECT_EQ(s.last_topic, n.summary) << "the summary ends a vehicle's stream";
    EXPECT_EQ(s.scans, static_cast<std::uint64_t>(s.seen.at(n.scan).first));
    // What a replay needs: every input read (each scan, its odometry increment, the start
    // heading, the GPS fixes: one every 0.2 s and the one read ahead) and every exchange.
    ASSERT_TRUE(s.seen.contains(n.input));
    const int scans = s.seen.at(n.scan).first;
    EXPECT_GE(s.seen.at(n.input).first, 2 * scans + 1 + scans / 2);
    ASSERT_TRUE(s.seen.contains(n.peer_exchange));
    EXPECT_EQ(s.seen.at(n.peer_exchange).first, s.seen.at(n.global_pose).first)
        << "one exchange per period";
  }
}

}  // namespace
}  // namespace vergence::sim
