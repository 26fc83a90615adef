// A grid vehicle's run replayed from what it published (coop/vehicle_log.hpp): its inputs and
// what the other vehicle sent it, with no DDS and no other vehicle. Same scenario and code: the
// same results to the last bit. A changed merging option is a valid run on the recorded data
// (the other vehicle's messages do not depend on this one's merge) and changes the merge.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "vergence/coop/vehicle_log.hpp"
#include "vergence/sim/campus.hpp"

namespace vergence::sim {
namespace {

namespace fs = std::filesystem;

class LogSink : public topics::Sink {
 public:
  explicit LogSink(const std::string& vehicle) : log(std::make_shared<coop::VehicleLog>(vehicle)) {}
  std::string name() const override { return "log"; }
  void receive(const topics::Message& m) override { log->add(m); }
  std::shared_ptr<coop::VehicleLog> log;
};

std::string slurp(const fs::path& p) {
  std::ifstream in{p, std::ios::binary};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json results(const fs::path& p) {
  std::ifstream in{p};
  nlohmann::json j = nlohmann::json::parse(in);
  j.erase("wall_time_s");
  return j;
}

struct CampusReplay : ::testing::Test {
  static void SetUpTestSuite() {
    const fs::path config{VERGENCE_CONFIG_DIR};
    const std::string uri = "file://" + (config / "dds" / "cyclonedds-loopback.xml").string();
    ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
    scenario = load_campus_scenario(config / "scenarios" / "two-vehicles-campus.yaml");
    scenario.duration_s = 6.0;  // the vehicles meet and merge from the first exchange on
    out = fs::temp_directory_path() / ("campus-replay-" + std::to_string(::getpid()));
    fs::remove_all(out);
    for (const std::string v : {"a", "b"}) {
      sinks[v] = std::make_shared<LogSink>(v);
      buses[v] = std::make_unique<topics::Bus>();
      buses[v]->attach_inline(sinks[v]);
    }
    errors = run_both(scenario, out / "run", "replay_test_", /*onto_buses=*/true);
    for (auto& [v, b] : buses)
      b->close();
  }

  // Both vehicles over DDS, each on its thread (publishing onto `buses`: the logs); their errors.
  static std::string run_both(const CampusScenario& sc, const fs::path& dir,
                              const std::string& prefix, bool onto_buses = false) {
    std::string failed;
    std::mutex m;
    std::vector<std::thread> vehicles;
    for (const std::string v : {"a", "b"}) {
      vehicles.emplace_back([&, v] {
        CampusVehicleOptions o;
        o.out_dir = dir;
        o.seed = 4;
        o.dds_domain = 1 + static_cast<std::uint32_t>(::getpid() % 200);
        o.topic_prefix = prefix + std::to_string(::getpid()) + "_";
        o.progress = false;
        if (onto_buses) o.bus = buses.at(v).get();
        try {
          run_campus_vehicle(sc, v, o);
        } catch (const std::exception& e) {
          std::lock_guard lock{m};
          failed += v + ": " + e.what() + "\n";
        }
      });
    }
    for (auto& t : vehicles)
      t.join();
    return failed;
  }
  static void TearDownTestSuite() {
    if (!::testing::UnitTest::GetInstance()->Failed()) fs::remove_all(out);
  }

  static bool replay(const CampusScenario& sc, const std::string& v, const fs::path& dir,
                     std::vector<std::string>* notes = nullptr,
                     std::function<void(double)> before_scan = {}) {
    CampusVehicleOptions o;
    o.out_dir = dir;
    o.seed = 4;
    o.progress = false;
    CampusVehicleReplay r;
    r.log = sinks[v]->log;
    r.robot = "replay_test_" + std::to_string(::getpid()) + "_" + v;
    r.other_robot = "replay_test_" + std::to_string(::getpid()) + "_" + (v == "a" ? "b" : "a");
    if (notes != nullptr) r.note = [notes](const std::string& n) { notes->push_back(n); };
    r.before_scan = std::move(before_scan);
    return replay_campus_vehicle(sc, v, o, r);
  }

  static CampusScenario scenario;
  static fs::path out;
  static std::map<std::string, std::shared_ptr<LogSink>> sinks;
  static std::map<std::string, std::unique_ptr<topics::Bus>> buses;
  static std::string errors;
};

CampusScenario CampusReplay::scenario;
fs::path CampusReplay::out;
std::map<std::string, std::shared_ptr<LogSink>> CampusReplay::sinks;
std::map<std::string, std::unique_ptr<topics::Bus>> CampusReplay::buses;
std::string CampusReplay::errors;

TEST_F(CampusReplay, EachVehicleReplaysItsRunBitForBit) {
  ASSERT_EQ(errors, "");
  for (const std::string v : {"a", "b"}) {
    SCOPED_TRACE("vehicle " + v);
    EXPECT_EQ(sinks[v]->log->exchanges(), 12U) << "one every 0.5 s";
    const fs::path dir = out / ("replay-" + v);
    std::vector<std::string> notes;
    EXPECT_TRUE(replay(scenario, v, dir, &notes));
    EXPECT_TRUE(notes.empty()) << notes.front();
    const nlohmann::json run = results(out / "run" / ("vehicle-" + v + ".json"));
    EXPECT_EQ(run, results(dir / ("vehicle-" + v + ".json")));
    EXPECT_GE(run["first_merge_s"].get<double>(), 0.0) << "it merged: the exchange mattered";
    for (const char* f : {"-local.pgm", "-merged.pgm", "-received.pgm", "-merged.yaml"}) {
      const std::string name = "vehicle-" + v + f;
      EXPECT_EQ(slurp(out / "run" / name), slurp(dir / name)) << name;
    }
  }
}

TEST_F(CampusReplay, AChangedMergingOptionRunsOnTheRecordedDataAndChangesTheMerge) {
  ASSERT_EQ(errors, "");
  CampusScenario changed = scenario;
  changed.generations_per_period = 1;
  changed.merge_unknown_value = 0.45;
  const fs::path dir = out / "changed";
  EXPECT_TRUE(replay(changed, "a", dir));
  const nlohmann::json run = results(out / "run" / "vehicle-a.json");
  const nlohmann::json again = results(dir / "vehicle-a.json");
  EXPECT_EQ(run["scans"], again["scans"]) << "the whole recording was used";
  EXPECT_NE(run["merges"], again["merges"]) << "the merge is the changed one";
  EXPECT_EQ(slurp(out / "run" / "vehicle-a-local.pgm"), slurp(dir / "vehicle-a-local.pgm"))
      << "the local SLAM does not depend on merging";
}

// `vergence replay --to S`: the recorded sources end at the scenario's (shorter) duration, as
// simulated ones do, so the replay of the 6 s run to 3 s is a run of 3 s — checked against one,
// run over DDS like the first. The replay's scans pass the pacing hook (--realtime) in order.
TEST_F(CampusReplay, AReplayEndingEarlierIsTheRunOfThatDuration) {
  ASSERT_EQ(errors, "");
  CampusScenario shorter = scenario;
  shorter.duration_s = 3.0;
  const fs::path run_dir = out / "run-3s";
  ASSERT_EQ(run_both(shorter, run_dir, "replay_test_3s_"), "");
  for (const std::string v : {"a", "b"}) {
    SCOPED_TRACE("vehicle " + v);
    const fs::path dir = out / ("replay-to-3s-" + v);
    std::vector<double> paced;
    EXPECT_TRUE(replay(shorter, v, dir, nullptr, [&paced](double t_s) { paced.push_back(t_s); }));
    const nlohmann::json three = results(run_dir / ("vehicle-" + v + ".json"));
    EXPECT_EQ(three["scans"].get<int>(), 31) << "0 to 3 s, both ends";
    EXPECT_EQ(three, results(dir / ("vehicle-" + v + ".json")));
    for (const char* f : {"-local.pgm", "-merged.pgm"}) {
      const std::string name = "vehicle-" + v + f;
      EXPECT_EQ(slurp(run_dir / name), slurp(dir / name)) << name;
    }
    ASSERT_EQ(paced.size(), 31U);
    EXPECT_TRUE(std::is_sorted(paced.begin(), paced.end()));
    EXPECT_NEAR(paced.back(), 3.0, 1e-9);
  }
}

TEST_F(CampusReplay, AnotherExchangePeriodIsAClearErrorNamingTheTimes) {
  ASSERT_EQ(errors, "");
  CampusScenario changed = scenario;
  changed.exchange_period_s = 1.0;  // the recording exchanged every 0.5 s
  try {
    replay(changed, "b", out / "wrong");
    ADD_FAILURE() << "no error";
  } catch (const coop::VehicleLogError& e) {
    EXPECT_NE(std::string{e.what()}.find("/b/peer_exchange: the replay exchanges at 1.000 s, the "
                                         "recording's next exchange is at 0.500 s"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace vergence::sim
