// A grid vehicle's files are written from what it published (vehicle_outputs.hpp): the sink
// is fed messages as run_vehicle publishes them, and its files are read back.
#include "vergence/coop/vehicle_outputs.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "vergence/grid/map_io.hpp"
#include "vergence/grid/occupancy_grid.hpp"

namespace vergence::coop {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("vergence-vehicle-outputs-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

json read_json(const fs::path& p) {
  std::ifstream in{p};
  return json::parse(in);
}

grid::OccupancyGrid small_map(double p) {
  grid::OccupancyGrid g(4, 3, 0.2, {-0.4, -0.3, 0.0});
  g.set_probability(1, 1, p);
  g.set_probability(2, 1, 0.0);
  return g;
}

class Fed {
 public:
  Fed() : outputs_{std::make_shared<VehicleOutputs>("a")} { bus_.attach_inline(outputs_); }
  template <class T>
  void publish(const std::string& topic, T m) {
    bus_.publish(topic, std::move(m));
  }
  VehicleOutputs& outputs() { return *outputs_; }
  const VehicleNames names{"a"};

 private:
  topics::Bus bus_;
  std::shared_ptr<VehicleOutputs> outputs_;
};

topics::VehicleSummary summary() {
  topics::VehicleSummary s;
  s.name = "a";
  s.other = "b";
  s.sim_time_s = 0.30000000000000004;  // as a sum of scan periods makes it: kept, not rounded
  s.scans = 3;
  s.resolution_m = 0.2;
  s.truth_other_in_self = {5.0, -1.0, 0.1};
  s.first_merge_s = 0.2;
  s.dds_dropped_poses = 2;
  return s;
}

TEST(VehicleOutputs, TheJsonAndTheMapsComeFromTheMessages) {
  Fed fed;
  const topics::Time stamp = topics::Time::from_seconds(0.1);
  fed.publish(
      fed.names.step,
      topics::VehicleStep{
          {stamp, "a/local_map"}, 0.1, {1.0, 2.0, 0.5}, {0.1, 0.2, 0.01}, {1.1, 2.1, 0.51}});
  fed.publish(fed.names.step, topics::VehicleStep{{stamp, "a/local_map"},
                                                  0.30000000000000004,
                                                  {1.5, 2.0, 0.5},
                                                  {0.6, 0.2, 0.01},
                                                  {1.6, 2.1, 0.51}});
  topics::MergeStep m;
  m.t_s = 0.2;
  m.prior = {6.0, -1.0, 0.3};
  m.estimate = {5.0, -1.5, 0.1};
  m.truth = {5.0, -1.0, 0.1};
  m.score = 0.8;
  m.points = 120;
  m.evaluations = 400;
  fed.publish(fed.names.merge, m);
  fed.publish(fed.names.local_map, occupancy_message(small_map(1.0), stamp, "a/local_map"));
  fed.publish(fed.names.received_map, occupancy_message(small_map(0.9), stamp, "b/local_map"));
  fed.publish(fed.names.merged_map, occupancy_message(small_map(0.5), stamp, "a/local_map"));
  EXPECT_FALSE(fed.outputs().complete());
  fed.publish(fed.names.summary, summary());
  ASSERT_TRUE(fed.outputs().complete());

  const fs::path dir = temp_dir("full");
  int scored = 0;
  fed.outputs().write(dir, [&scored](json& out) {
    ++scored;
    out["counts"] = {{"total", 7}};
  });
  EXPECT_EQ(scored, 1);
  const json v = read_json(dir / "vehicle-a.json");
  EXPECT_EQ(v["name"], "a");
  EXPECT_EQ(v["other"], "b");
  EXPECT_EQ(v["sim_time_s"].get<double>(), 0.30000000000000004);
  EXPECT_EQ(v["scans"], 3);
  EXPECT_EQ(v["counts"]["total"], 7) << "what only the truth knows is added";
  EXPECT_EQ(v["dds_dropped"]["poses"], 2);
  ASSERT_EQ(v["trajectory"].size(), 2U);
  EXPECT_EQ(v["trajectory"][1][0].get<double>(), 0.30000000000000004);
  EXPECT_EQ(v["trajectory"][1][1], json::array({1.5, 2.0, 0.5})) << "the truth";
  EXPECT_EQ(v["trajectory"][1][2], json::array({0.6, 0.2, 0.01})) << "the local pose";
  ASSERT_EQ(v["merges"].size(), 1U);
  const json& merge = v["merges"][0];
  EXPECT_DOUBLE_EQ(merge["translation_error_m"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(merge["rotation_error_rad"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(merge["prior_translation_error_m"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(merge["prior_rotation_error_rad"].get<double>(), 0.2);
  EXPECT_EQ(merge["points"], 120);
  EXPECT_EQ(v["maps"]["merged"], "vehicle-a-merged.yaml");
  for (const char* f :
       {"vehicle-a-local.yaml", "vehicle-a-local.pgm", "vehicle-a-received.yaml",
        "vehicle-a-merged.pgm", "vehicle-a-overlay-before.png", "vehicle-a-overlay-after.png"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  // The local map as map_server reads it: the same cells, at the run's resolution.
  const grid::OccupancyGrid back = grid::load_map(dir / "vehicle-a-local.yaml");
  EXPECT_EQ(back.width(), 4);
  EXPECT_EQ(back.height(), 3);
  EXPECT_DOUBLE_EQ(back.resolution_m(), 0.2);
  EXPECT_DOUBLE_EQ(back.origin().x, -0.4);
  EXPECT_GT(back.probability(1, 1), 0.9);
  EXPECT_LT(back.probability(2, 1), 0.1);
  EXPECT_FALSE(back.is_known(0, 0));
  fs::remove_all(dir);
}

TEST(VehicleOutputs, WithoutAMergeOnlyTheLocalMapIsWritten) {
  Fed fed;
  fed.publish(fed.names.local_map,
              occupancy_message(small_map(1.0), topics::Time::from_seconds(1.0), "a/local_map"));
  fed.publish(fed.names.summary, summary());
  const fs::path dir = temp_dir("alone");
  fed.outputs().write(dir);
  const json v = read_json(dir / "vehicle-a.json");
  EXPECT_TRUE(v["merges"].empty());
  EXPECT_EQ(v["maps"], json({{"local", "vehicle-a-local.yaml"}}));
  EXPECT_FALSE(fs::exists(dir / "vehicle-a-merged.yaml"));
  fs::remove_all(dir);
}

TEST(VehicleOutputs, AnotherVehiclesTopicsAreNotItsOwn) {
  Fed fed;
  EXPECT_TRUE(fed.outputs().wants("/a/step"));
  EXPECT_FALSE(fed.outputs().wants("/b/step"));
  EXPECT_FALSE(fed.outputs().wants("/a/scan")) << "scans are not in its files";
}

TEST(VehicleOutputs, ARunThatNeverEndedIsAClearErrorNotAHalfFile) {
  Fed fed;
  const fs::path dir = temp_dir("unfinished");
  try {
    fed.outputs().write(dir);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string{e.what()}.find("vehicle-a: the vehicle published no summary"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "vehicle-a.json"));
}

}  // namespace
}  // namespace vergence::coop
