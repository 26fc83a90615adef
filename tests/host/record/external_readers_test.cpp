// Our files read by readers we did not write: @mcap/core (Foxglove's MCAP library, the one
// Foxglove opens files with) reads them through the index with every CRC checked, and
// @foxglove/rosmsg + @foxglove/rosmsg2-serialization decode every message of every channel
// with the schema text the file carries (tests/js/check_mcap.mjs). One message of every type
// the stream publishes, with each compression; a few decoded values are compared with what was
// written. A truncated file is read by @mcap/core's linear reader too: it sees the same
// messages ours recovers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "record_test_util.hpp"
#include "sample_messages.hpp"
#include "shell.hpp"
#include "vergence/record/reader.hpp"
#include "vergence/record/topic_writer.hpp"

namespace vergence::record {
namespace {

using nlohmann::json;

const std::filesystem::path kJs = std::filesystem::path{VERGENCE_SOURCE_DIR} / "tests" / "js";

// The node script's result for the files, or a test failure saying why there is none.
json run_node(const std::vector<std::filesystem::path>& files, bool linear,
              const std::filesystem::path& out) {
  std::string command = "node '" + (kJs / "check_mcap.mjs").string() + "'" +
                        (linear ? " --linear" : "") + " --out '" + out.string() + "'";
  for (const auto& f : files)
    command += " '" + f.string() + "'";
  const auto result = vergence::test::run(command);
  EXPECT_EQ(result.status, 0) << command << "\n" << result.text;
  std::ifstream in(out);
  if (!in) {
    ADD_FAILURE() << "no result from " << command << "\n" << result.text;
    return json::array();
  }
  return json::parse(in);
}

class ExternalReaders : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kJs / "node_modules" / "@mcap" / "core"))
      FAIL() << kJs / "node_modules"
             << " is missing: run scripts/setup (it runs `npm ci` in tests/js)";
  }
};

TEST_F(ExternalReaders, DecodeEveryChannelOfEveryCompression) {
  const auto dir = test::scratch_dir();
  const auto samples = test::sample_messages();
  std::vector<std::filesystem::path> files;
  for (const auto compression : {Compression::none, Compression::zstd, Compression::lz4}) {
    WriterOptions options;
    options.compression = compression;
    options.chunk_size = 600;  // several chunks, some messages alone in one
    const auto path =
        dir / ("all-types-" +
               (compression == Compression::none ? std::string{"none"}
                                                 : std::string{compression_name(compression)}) +
               ".mcap");
    Writer w{path, options};
    TopicWriter topics{w};
    std::uint64_t t = 1'000'000;
    for (const auto& s : samples)
      topics.write(topics::Message{s.topic, topics::Time{12, 345'000'000},
                                   std::make_shared<topics::Payload>(s.payload)},
                   t += 1000);
    w.add_metadata("run", {{"scenario", "corridor-round-trip"}});
    w.close();
    files.push_back(path);
  }
  const json results = run_node(files, false, dir / "result.json");
  ASSERT_EQ(results.size(), files.size()) << results.dump(1);
  for (const auto& r : results) {
    SCOPED_TRACE(r.value("file", std::string{"?"}));
    ASSERT_FALSE(r.contains("error")) << r.dump(1);
    EXPECT_EQ(r["profile"], "ros2");
    EXPECT_EQ(r["messages"], samples.size());
    EXPECT_EQ(r["statistics_messages"], samples.size());
    EXPECT_GT(r["chunks"].get<int>(), 3);
    EXPECT_EQ(r["metadata"][0]["metadata"]["scenario"], "corridor-round-trip");
    const json& c = r["channels"];
    ASSERT_EQ(c.size(), samples.size());
    for (const auto& s : samples) {
      EXPECT_EQ(c[s.topic]["count"], 1) << s.topic;
      std::visit(
          [&](const auto& m) {
            EXPECT_EQ(c[s.topic]["schema"], std::string{std::decay_t<decltype(m)>::kRosType});
          },
          s.payload);
    }
    const json& left = c["/camera/left/image_raw"]["first"];
    EXPECT_EQ(left["header"]["frame_id"], "left_camera_optical_frame");
    EXPECT_EQ(left["header"]["stamp"]["sec"], 12);
    EXPECT_EQ(left["header"]["stamp"]["nanosec"], 345'000'000);
    EXPECT_EQ(left["width"], 8);
    EXPECT_EQ(left["encoding"], "mono8");
    EXPECT_EQ(left["data"][0], 10);
    EXPECT_EQ(left["data"][1], 13);
    const json& right = c["/camera/right/image_raw"]["first"];
    EXPECT_EQ(right["encoding"], "rgb8");
    EXPECT_EQ(right["data"]["length"], 96);
    const json& info = c["/camera/left/camera_info"]["first"];
    EXPECT_EQ(info["distortion_model"], "plumb_bob");
    EXPECT_EQ(info["d"][0], -0.25);
    EXPECT_EQ(info["k"][2], 320.25);
    EXPECT_EQ(info["p"][6], 240.75);
    EXPECT_EQ(info["roi"]["do_rectify"], true);
    const json& joints = c["/joint_states"]["first"];
    EXPECT_EQ(joints["name"][2], "head_vergence_left");
    EXPECT_EQ(joints["position"][3], -0.0625);
    const json& tf = c["/tf"]["first"]["transforms"];
    EXPECT_EQ(tf[1]["header"]["frame_id"], "odom");
    EXPECT_EQ(tf[1]["child_frame_id"], "base_link");
    EXPECT_EQ(tf[1]["transform"]["translation"]["x"], 3.25);
    EXPECT_EQ(tf[0]["transform"]["rotation"]["w"], 0.8);
    EXPECT_EQ(c["/slam/pose"]["first"]["pose"]["covariance"][7], 0.02);
    EXPECT_EQ(c["/odom"]["first"]["twist"]["twist"]["angular"]["z"], -0.15);
    const json& grid = c["/a/local_map"]["first"];
    EXPECT_EQ(grid["info"]["width"], 3);
    EXPECT_EQ(grid["data"], json::array({-1, 0, 100, 50, -1, 7}));
    EXPECT_EQ(c["/a/scan"]["first"]["ranges"][3], 8.25);
    const json& frame = c["/headlink/frames"]["first"];
    EXPECT_EQ(frame["data"], json::array({0x00, 0x7f, 0x80, 0xff, 0x01}));
    EXPECT_EQ(frame["can_id"], 0x1234567);
    EXPECT_EQ(frame["direction"], 1);
    EXPECT_EQ(frame["can_extended"], true);
    EXPECT_EQ(c["/a/fix"]["first"]["latitude"], 48.858844);
    EXPECT_EQ(c["/a/fix"]["first"]["status"]["status"], 0);
    const json& markers = c["/slam/landmarks"]["first"]["markers"];
    EXPECT_EQ(markers[0]["ns"], "landmarks");
    EXPECT_EQ(markers[0]["id"], 17);
    EXPECT_EQ(markers[0]["points"][1]["y"], 2.5);
    EXPECT_EQ(markers[1]["text"], "label 18");
    const json& log = c["/rosout"]["first"];
    EXPECT_EQ(log["level"], 40);
    EXPECT_EQ(log["msg"], "head controller lost: no reply for 250 ms");
    EXPECT_EQ(log["line"], 321);
    const json& step = c["/slam/step"]["first"];
    EXPECT_EQ(step["estimate"]["z_m"], 2.5);
    EXPECT_EQ(step["visible_ids"], json::array({1, 4, 9}));
    EXPECT_EQ(step["visible_volumes"][1], 0.0025);
    EXPECT_EQ(step["measured"], true);
    const json& features = c["/slam/features"]["first"];
    EXPECT_EQ(features["caption"], "t = 30 s");
    EXPECT_EQ(features["features"][0]["label"], "door-left");
    EXPECT_EQ(features["features"][0]["successes"], 11);
    const json& run = c["/run/info"]["first"];
    EXPECT_EQ(run["seed"], "12345678901234");  // a uint64, decoded as a bigint
    EXPECT_EQ(run["obstacles"][0]["label"], "pillar");
    EXPECT_EQ(run["waypoints"][1]["z_m"], 6.0);
    const json& summary = c["/run/summary"]["first"];
    EXPECT_EQ(summary["measurements"], "250");
    EXPECT_EQ(summary["head_faulted_message"], "pan: following error");
    EXPECT_EQ(summary["metric_names"][1], "final_selection");
  }
}

TEST_F(ExternalReaders, ALinearReaderSeesWhatOursRecoversFromATruncatedFile) {
  const auto dir = test::scratch_dir();
  WriterOptions options;
  options.chunk_size = 8 * 1024;
  {
    Writer w{dir / "full.mcap", options};
    TopicWriter topics{w};
    for (std::uint32_t i = 0; i < 400; ++i) {
      topics::JointState j;
      j.header.stamp.sec = static_cast<std::int32_t>(i);
      j.name = {"head_pan", "head_elevation"};
      j.position = {0.001 * i, -0.002 * i};
      topics.write("/joint_states", j, 1000 + i);
    }
    w.close();
  }
  const auto bytes = test::read_bytes(dir / "full.mcap");
  test::write_bytes(dir / "cut.mcap", bytes, bytes.size() * 3 / 5);
  const Reader ours{dir / "cut.mcap"};
  ASSERT_TRUE(ours.recovery().truncated);
  ASSERT_GT(ours.recovery().messages, 0u);
  const json results = run_node({dir / "cut.mcap"}, true, dir / "result.json");
  ASSERT_EQ(results.size(), 1u);
  EXPECT_FALSE(results[0]["complete"].get<bool>());
  EXPECT_EQ(results[0]["messages"], ours.recovery().messages) << ours.recovery().summary;
  std::cout << "ours: " << ours.recovery().summary
            << "\n@mcap/core McapStreamReader: " << results[0]["messages"] << " messages, "
            << results[0]["unread_bytes"] << " bytes left unparsed, error: " << results[0]["error"]
            << "\n";
}

}  // namespace
}  // namespace vergence::record
