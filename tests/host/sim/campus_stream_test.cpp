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
#include "vergence/grid/geodesy.hpp"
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
    if (const auto* in = m.get<topics::VehicleInput>()) {
      if (in->kind == topics::VehicleInput::kGpsFix) gps_inputs.push_back(*in);
      if (in->kind == topics::VehicleInput::kIncrement)
        dead_reckoned = dead_reckoned.compose({in->values[0], in->values[1], in->values[2]});
    }
    if (const auto* f = m.get<topics::NavSatFix>()) fixes.push_back(*f);
    if (const auto* o = m.get<topics::Odometry>(); o && m.topic.ends_with("/odom")) odom = *o;
    if (const auto* tf = m.get<topics::TFMessage>()) transforms = *tf;
  }
  std::mutex mutex;
  std::map<std::string, std::pair<int, double>> seen;
  bool backwards = false;
  std::string map_frame, scan_frame, last_topic;
  std::uint64_t scans = 0;
  std::vector<topics::VehicleInput> gps_inputs;
  std::vector<topics::NavSatFix> fixes;
  grid::Pose2 dead_reckoned{};  // the recorded increments composed
  topics::Odometry odom;        // the last /<name>/odom
  topics::TFMessage transforms;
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
    // The raw sensors as ROS types: a NavSatFix per fix used (all read but the one read ahead
    // past the end), in order, on the scenario's datum, that turns back into the fix (the
    // global frame's x is W's z, its y W's x); an Odometry per scan, the increments composed;
    // /tf through <name>/odom.
    ASSERT_GE(s.fixes.size() + 1, s.gps_inputs.size());
    ASSERT_LE(s.fixes.size(), s.gps_inputs.size());
    ASSERT_GE(s.fixes.size(), 10U);
    const grid::LocalTangentPlane plane{sc.datum};
    for (std::size_t i = 0; i < s.fixes.size(); ++i) {
      const Eigen::Vector2d en = coop::fix_east_north(s.fixes[i], plane);
      EXPECT_NEAR(en.x(), s.gps_inputs[i].values[1], 1e-6) << "fix " << i;
      EXPECT_NEAR(en.y(), s.gps_inputs[i].values[0], 1e-6) << "fix " << i;
      EXPECT_EQ(s.fixes[i].position_covariance[0],
                s.gps_inputs[i].values[2] * s.gps_inputs[i].values[2]);
      EXPECT_NEAR(s.fixes[i].header.stamp.seconds(), s.gps_inputs[i].t_s, 1e-9);
    }
    ASSERT_TRUE(s.seen.contains(n.odom));
    EXPECT_EQ(s.seen.at(n.odom).first, scans) << "an increment per scan";
    EXPECT_EQ(s.odom.header.frame_id, n.odom_frame);
    EXPECT_NEAR(s.odom.pose.pose.position.x, s.dead_reckoned.x, 1e-9);
    EXPECT_NEAR(s.odom.pose.pose.position.y, s.dead_reckoned.y, 1e-9);
    EXPECT_GT(s.odom.twist.twist.linear.x, 1.0) << "a and b drive at 5 and 2.5 m/s";
    ASSERT_EQ(s.transforms.transforms.size(), 3U);
    EXPECT_EQ(s.transforms.transforms[2].child_frame_id, n.base_frame);
    EXPECT_EQ(s.transforms.transforms[2].header.frame_id, n.odom_frame);
  }
}

}  // namespace
}  // namespace vergence::sim
