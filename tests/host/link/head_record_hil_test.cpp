// `vergence head monitor --record` and `--live` against the firmware core in
// `vergence-hil --pty`; the live view read by a Foxglove client we did not write
// (tests/js/live_client.mjs: @foxglove/ws-protocol, rosmsg2-serialization), and the
// recording it writes: complete after --duration and after SIGTERM, read by readers we did not
// write (@mcap/core with every CRC, rosmsg2-serialization from the schema in the file:
// tests/js/check_mcap.mjs), its frames channel carrying the catalogue in its metadata, and
// `vergence head decode FILE.mcap` giving the Hello, the heartbeats and the telemetry back with
// their direction and host times, as text and as JSON.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "free_port.hpp"
#include "headlink/messages.hpp"
#include "hil_process.hpp"
#include "shell.hpp"
#include "vergence/record/reader.hpp"
#include "vergence/topics/names.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using vergence::test::Output;
using vergence::test::run;

const fs::path kJs = fs::path{VERGENCE_SOURCE_DIR} / "tests" / "js";

class HeadRecord : public ::testing::Test {
 protected:
  HeadRecord()
      : dir_(vergence::test::fresh_dir("head_record")),
        hil_(VERGENCE_HIL_EXE, VERGENCE_SOURCE_DIR "/config/robot/default.yaml", 60.0) {}
  ~HeadRecord() override { fs::remove_all(dir_); }

  std::string monitor(const std::string& args) const {
    return std::string{VERGENCE_EXE} + " head monitor " + args + " --serial " + hil_.pty();
  }
  static std::string decode(const fs::path& file, const std::string& args = "") {
    return std::string{VERGENCE_EXE} + " head decode " + args + " '" + file.string() + "'";
  }

  fs::path dir_;
  vergence::test::HilProcess hil_;
};

std::string metadata_of(const vergence::record::Reader& r, const std::string& key) {
  for (const auto& [id, c] : r.channels())
    if (c.topic == vergence::topics::topic::kHeadlinkFrames) {
      const auto it = c.metadata.find(key);
      return it == c.metadata.end() ? "(none)" : it->second;
    }
  return "(no channel)";
}

TEST_F(HeadRecord, MonitorRecordsTheLinkAndDecodeReadsItBack) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const fs::path file = dir_ / "sub" / "monitor.mcap";  // a folder that is not there yet
  const Output m = run(monitor("--json --duration 1.5 --record " + file.string()));
  ASSERT_EQ(m.status, 0) << m.text;
  EXPECT_NE(m.text.find("monitor: recorded "), std::string::npos) << m.text;

  // Complete (read through its footer) with the catalogue in the channel's metadata.
  {
    const vergence::record::Reader r{file};
    EXPECT_TRUE(r.recovery().indexed);
    char hash[16];
    std::snprintf(hash, sizeof hash, "0x%08x", headlink::kSchemaHash);
    EXPECT_EQ(metadata_of(r, "schema_hash"), hash);
    EXPECT_EQ(metadata_of(r, "protocol_version"), std::to_string(headlink::kProtocolMajor) + "." +
                                                      std::to_string(headlink::kProtocolMinor));
    EXPECT_EQ(metadata_of(r, "transport").rfind("serial:", 0), 0U) << metadata_of(r, "transport");
  }

  // Readers we did not write.
  ASSERT_TRUE(fs::exists(kJs / "node_modules" / "@mcap" / "core"))
      << "run scripts/setup (npm ci in tests/js)";
  const fs::path result = dir_ / "check.json";
  const Output node = run("node '" + (kJs / "check_mcap.mjs").string() + "' --out '" +
                          result.string() + "' '" + file.string() + "'");
  ASSERT_EQ(node.status, 0) << node.text;
  std::ifstream in{result};
  const json checked = json::parse(in);
  ASSERT_EQ(checked.size(), 1U);
  const json& channels = checked[0]["channels"];
  ASSERT_TRUE(channels.contains("/headlink/frames")) << checked.dump(1);
  EXPECT_EQ(channels["/headlink/frames"]["schema"], "vergence_msgs/msg/HeadlinkFrame");
  // 1.5 s of AxisStates at 200 Hz, heartbeats at 20 Hz, the handshake: hundreds of frames.
  EXPECT_GT(channels["/headlink/frames"]["count"].get<int>(), 100);
  EXPECT_EQ(channels["/headlink/frames"]["first"]["direction"], 0) << "the host's Hello first";
  EXPECT_TRUE(channels["/headlink/frames"]["first"]["data"].is_array());
  ASSERT_TRUE(channels.contains("/joint_states")) << checked.dump(1);
  EXPECT_GT(channels["/joint_states"]["count"].get<int>(), 50);
  EXPECT_EQ(channels["/joint_states"]["first"]["name"][0], "head_pan");

  // The messages again, as `head decode` prints a capture's, with direction and host time.
  const Output text = run(decode(file));
  ASSERT_EQ(text.status, 0) << text.text;
  EXPECT_NE(text.text.find(") tx 1->10 Hello "), std::string::npos) << text.text.substr(0, 2000);
  EXPECT_NE(text.text.find(") rx 10->1 Hello "), std::string::npos) << text.text.substr(0, 2000);
  EXPECT_NE(text.text.find(") tx 1->10 Heartbeat "), std::string::npos);
  EXPECT_NE(text.text.find(") rx 10->1 AxisStates "), std::string::npos);
  // The emulator streams telemetry before the monitor opens the pty, and a write that found the
  // pty full leaves a frame cut in two: its tail can be the first thing the monitor reads (seen
  // once in CI: "703 recorded frames, 1 framing errors", 922 write failures on the node's side).
  // That one frame at the join is the only framing error a clean link may show.
  const auto errors_at = text.text.find(" framing errors");
  ASSERT_NE(errors_at, std::string::npos) << text.text;
  const auto count_at = text.text.rfind(' ', errors_at - 1);
  EXPECT_LE(std::stoi(text.text.substr(count_at + 1, errors_at - count_at - 1)), 1) << text.text;

  const Output js = run(decode(file, "--json"));
  ASSERT_EQ(js.status, 0) << js.text;
  std::istringstream lines{js.text};
  std::size_t rx = 0, tx = 0;
  double last_rx = -1;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("decode: ", 0) == 0) continue;  // the summary on stderr
    const json j = json::parse(line);
    ASSERT_TRUE(j.contains("time_s")) << line;
    if (j["direction"] == "rx") {
      ++rx;
      EXPECT_GE(j["time_s"].get<double>(), last_rx) << "received in order";
      last_rx = j["time_s"].get<double>();
    } else {
      EXPECT_EQ(j["direction"], "tx") << line;
      ++tx;
    }
  }
  EXPECT_GT(rx, 100U);
  EXPECT_GT(tx, 10U);
  EXPECT_GT(last_rx, 1.0) << "host seconds since the monitor started";
  EXPECT_LT(last_rx, 30.0);
}

// Ended by SIGTERM (a service manager stopping it): it exits cleanly and the file has its footer.
TEST_F(HeadRecord, AMonitorEndedBySigtermLeavesACompleteFile) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const fs::path file = dir_ / "term.mcap";
  // timeout(1) sends SIGTERM after 1.5 s and, with --preserve-status, exits as monitor did:
  // 0 for a clean end, 143 had the signal killed it.
  const Output m = run("(timeout --preserve-status -s TERM 1.5 " +
                       monitor("--json --record " + file.string()) + " > /dev/null)");
  EXPECT_EQ(m.status, 0) << m.text;
  EXPECT_NE(m.text.find("monitor: recorded "), std::string::npos) << m.text;
  const vergence::record::Reader r{file};
  EXPECT_TRUE(r.recovery().indexed) << r.recovery().summary;
  ASSERT_TRUE(r.statistics().has_value());
  EXPECT_GT(r.statistics()->message_count, 100U);
  const Output text = run(decode(file));
  EXPECT_EQ(text.status, 0) << text.text;
  EXPECT_NE(text.text.find(" AxisStates "), std::string::npos);
}

// `head monitor --live`: the head controller's status (its mode, faults, axes, the link's
// counters), its joint states and the link's frames, to a Foxglove client we did not write.
TEST_F(HeadRecord, MonitorServesTheHeadLiveToAFoxgloveClient) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const std::string port = std::to_string(vergence::test::free_port());
  const fs::path result = dir_ / "client.json";
  // The monitor in the background for 5 s; the client joins as it starts and listens 3 s.
  const Output both = run(monitor("--duration 5 --live 127.0.0.1:" + port) + " > '" +
                          (dir_ / "monitor.log").string() + "' 2>&1 & node '" +
                          (kJs / "live_client.mjs").string() + "' ws://127.0.0.1:" + port + " 3 '" +
                          result.string() + "'; c=$?; wait $! || c=9; exit $c");
  std::ifstream log_file{dir_ / "monitor.log"};
  const std::string log{std::istreambuf_iterator<char>{log_file}, {}};
  ASSERT_EQ(both.status, 0) << both.text << "\n" << log;
  EXPECT_NE(log.find("monitor: live view on ws://127.0.0.1:" + port), std::string::npos) << log;
  std::ifstream in{result};
  const json r = json::parse(in);
  EXPECT_TRUE(r["error"].is_null()) << r["error"];
  for (const char* topic : {"/head/status", "/joint_states", "/headlink/frames"}) {
    SCOPED_TRACE(topic);
    ASSERT_TRUE(r["channels"].contains(topic)) << r["channels"].dump(1);
    const auto& c = r["channels"][topic];
    EXPECT_EQ(c["decoded"], c["count"]);
    EXPECT_TRUE(c["errors"].empty()) << c["errors"];
  }
  // About 10 Hz of status for the 3 s it listened; the node's telemetry at 200 Hz.
  EXPECT_GE(r["channels"]["/head/status"]["count"].get<int>(), 15);
  EXPECT_GE(r["channels"]["/joint_states"]["count"].get<int>(), 100);
  EXPECT_EQ(r["channels"]["/head/status"]["schemaName"], "vergence_msgs/msg/HeadStatus");
  const json& status = r["channels"]["/head/status"]["first"];
  EXPECT_TRUE(status["link_up"].get<bool>()) << status;
  EXPECT_EQ(status["node_mode"], "operational") << status;
  EXPECT_EQ(status["axis_names"][0], "head_pan") << status;
  EXPECT_GT(status["frames_received"].get<int>(), 0) << status;
}

}  // namespace
