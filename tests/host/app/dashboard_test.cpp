// The dashboard page that `vergence run --live` serves at / (host/live/www, docs/live.md), with
// clients we did not write: Debian's chromium, headless, driven by puppeteer-core
// (tests/js/dashboard_check.mjs) opens it on a running simulation and waits until it has drawn
// images, map and plots from live data, with no console error, page error or failed request;
// and the page's own CDR decoder agrees with @foxglove/rosmsg2-serialization on every message of
// the run (tests/js/dashboard_cdr_check.mjs). The screenshots are kept in the test's output
// folder (build/.../tests/host/app/dashboard/<case>/). Loopback only.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.hpp"
#if defined(VERGENCE_HIL_EXE)
#include "hil_process.hpp"
#endif

extern char** environ;

namespace vergence::app {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::slurp;

const fs::path kJs = fs::path{VERGENCE_SOURCE_DIR} / "tests" / "js";

// The case's output folder, emptied.
fs::path outputs(const std::string& name) {
  const fs::path p = fs::path{VERGENCE_BINARY_DIR} / "tests" / "host" / "app" / "dashboard" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// `vergence ARGS…` as a child process of its own (so that a test can kill it), its stderr in a
// file; killed when the object goes.
class RunProcess {
 public:
  RunProcess(const std::vector<std::string>& args, const fs::path& err) : err_(err) {
    std::vector<std::string> argv{VERGENCE_EXE};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> c;
    for (auto& a : argv)
      c.push_back(a.data());
    c.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, c[0], &actions, nullptr, c.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~RunProcess() { kill(SIGKILL); }
  RunProcess(const RunProcess&) = delete;
  RunProcess& operator=(const RunProcess&) = delete;

  bool started() const { return pid_ > 0; }
  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return false;
    }
    return true;
  }
  void kill(int signal) {
    if (pid_ <= 0) return;
    ::kill(pid_, signal);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  // The port of the line the run prints when its live server listens ("dashboard:
  // http://127.0.0.1:PORT/"), or 0 if the run ends or `within` passes without one.
  int dashboard_port(std::chrono::seconds within) {
    const std::string key = "dashboard: http://127.0.0.1:";
    const auto deadline = std::chrono::steady_clock::now() + within;
    while (std::chrono::steady_clock::now() < deadline) {
      const std::string text = slurp(err_);
      const auto at = text.find(key);
      if (at != std::string::npos) {
        const auto end = text.find('/', at + key.size());
        if (end != std::string::npos) return std::stoi(text.substr(at + key.size()));
      }
      if (!running()) return 0;
      std::this_thread::sleep_for(100ms);
    }
    return 0;
  }

 private:
  fs::path err_;
  pid_t pid_ = -1;
};

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in{p};
  return nlohmann::json::parse(in, nullptr, false);
}

std::string node(const std::string& script, const std::string& args, const fs::path& log) {
  return "node '" + (kJs / script).string() + "' " + args + " > '" + log.string() + "' 2>&1";
}

std::vector<std::string> vision_run(const fs::path& dir, const std::string& port, int seconds) {
  return {"run",
          "--scenario",
          "corridor-round-trip",
          "--realtime",
          "--duration",
          std::to_string(seconds),
          "--no-record",
          "--out",
          (dir / "out").string(),
          "--live",
          "127.0.0.1:" + port};
}

bool wait_for_file(const fs::path& p, std::chrono::seconds within) {
  const auto deadline = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(p)) return true;
    std::this_thread::sleep_for(100ms);
  }
  return false;
}

TEST(Dashboard, TheServerServesThePageAndItsDecoderAgreesWithTheReferenceOnEveryMessage) {
  const fs::path dir = outputs("decoder");
  RunProcess run{vision_run(dir, "0", 30), dir / "run.err"};
  ASSERT_TRUE(run.started());
  const int port = run.dashboard_port(30s);
  ASSERT_GT(port, 0) << slurp(dir / "run.err");
  const std::string url = "ws://127.0.0.1:" + std::to_string(port);
  const fs::path result = dir / "cdr.json";
  const std::string cmd =
      node("dashboard_cdr_check.mjs", url + " 8 '" + result.string() + "'", dir / "cdr.log");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << slurp(dir / "cdr.log");
  const nlohmann::json r = read_json(result);
  ASSERT_TRUE(r.is_object()) << slurp(dir / "cdr.log");
  EXPECT_TRUE(r["error"].is_null()) << r["error"];
  for (const char* topic :
       {"/run/info", "/slam/step", "/slam/features", "/slam/search", "/joint_states",
        "/camera/left/image_raw", "/camera/right/image_raw", "/tf", "/slam/landmarks", "/odom",
        "/head/status", "/headlink/frames"}) {
    SCOPED_TRACE(topic);
    ASSERT_TRUE(r["channels"].contains(topic)) << r["channels"].dump(1);
    const auto& c = r["channels"][topic];
    EXPECT_TRUE(c["schemaError"].is_null()) << c["schemaError"];
    EXPECT_GE(c["count"].get<int>(), 1);
    EXPECT_EQ(c["compared"], c["count"]) << c["mismatches"];
    EXPECT_TRUE(c["mismatches"].empty()) << c["mismatches"];
    EXPECT_GE(c["truncations"].get<int>(), 20);
    EXPECT_TRUE(c["truncationErrors"].empty()) << c["truncationErrors"];
  }
  // Every channel, not only those the page draws.
  for (const auto& [topic, c] : r["channels"].items()) {
    EXPECT_TRUE(c["mismatches"].empty()) << topic << ": " << c["mismatches"];
    EXPECT_TRUE(c["schemaError"].is_null()) << topic << ": " << c["schemaError"];
  }
  EXPECT_GE(r["channels"]["/camera/left/image_raw"]["compared"].get<int>(), 10);
}

TEST(Dashboard, ChromiumDrawsAVisionRunFromLiveDataWithoutAnError) {
  const fs::path dir = outputs("vision");
  RunProcess run{vision_run(dir, "0", 60), dir / "run.err"};
  ASSERT_TRUE(run.started());
  const int port = run.dashboard_port(30s);
  ASSERT_GT(port, 0) << slurp(dir / "run.err");
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/";
  EXPECT_NE(slurp(dir / "run.err").find("run: live view on ws://127.0.0.1:" + std::to_string(port)),
            std::string::npos);
  const std::string cmd =
      node("dashboard_check.mjs", "vision " + url + " '" + dir.string() + "' --settle 3",
           dir / "browser.log");
  const int status = std::system(cmd.c_str());
  const nlohmann::json r = read_json(dir / "result.json");
  ASSERT_TRUE(r.is_object()) << slurp(dir / "browser.log");
  EXPECT_EQ(status, 0) << r.dump(1) << "\n" << slurp(dir / "browser.log");
  EXPECT_TRUE(r["ok"].get<bool>()) << r.dump(1);
  EXPECT_TRUE(r["errors"].empty()) << r["errors"];
  // Drawn from messages, again and again: the cameras at their rate (5 Hz for some seconds).
  EXPECT_GE(r["rendered"]["images"].get<int>(), 10) << r["rendered"];
  EXPECT_GE(r["rendered"]["map"].get<int>(), 5);
  EXPECT_GE(r["rendered"]["joints"].get<int>(), 10);
  EXPECT_GE(r["rendered"]["volumes"].get<int>(), 5);
  EXPECT_GE(r["rendered"]["timeline"].get<int>(), 5);
  // The simulated head controller's status (/head/status).
  EXPECT_GE(r["rendered"]["head"].get<int>(), 3);
  const std::string head = r.value("headText", "");
  for (const char* text : {"link up", "mode operational", "health nominal", "frames sent"})
    EXPECT_NE(head.find(text), std::string::npos) << text << " in: " << head;
  EXPECT_FALSE(r["banners"]["server"].get<bool>());
  EXPECT_EQ(r["decodeErrors"], 0);
  EXPECT_EQ(r["handlerErrors"], 0);
  EXPECT_TRUE(fs::file_size(dir / "dashboard.png") > 10000U) << "the screenshot";
}

TEST(Dashboard, WhenTheServerGoesTheBannerShowsAndWhenItIsBackItGoes) {
  const fs::path dir = outputs("lost");
  auto first = std::make_unique<RunProcess>(vision_run(dir, "0", 60), dir / "run1.err");
  ASSERT_TRUE(first->started());
  const int port = first->dashboard_port(30s);
  ASSERT_GT(port, 0) << slurp(dir / "run1.err");
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/";
  const std::string cmd =
      node("dashboard_check.mjs", "lost " + url + " '" + dir.string() + "' --settle 1",
           dir / "browser.log");
  int status = -1;
  std::thread browser{[&] { status = std::system(cmd.c_str()); }};
  // The page has drawn: the run dies (no goodbye from its server).
  const bool ready = wait_for_file(dir / "ready", 60s);
  first->kill(SIGKILL);
  // The banner is up: a new run on the same port, which the page finds again.
  const bool banner = ready && wait_for_file(dir / "banner", 40s);
  std::unique_ptr<RunProcess> second;
  if (banner)
    second =
        std::make_unique<RunProcess>(vision_run(dir, std::to_string(port), 60), dir / "run2.err");
  browser.join();
  const nlohmann::json r = read_json(dir / "result.json");
  ASSERT_TRUE(ready) << slurp(dir / "browser.log");
  ASSERT_TRUE(banner) << r.dump(1) << slurp(dir / "browser.log");
  ASSERT_TRUE(r.is_object()) << slurp(dir / "browser.log");
  EXPECT_EQ(status, 0) << r.dump(1) << "\n" << slurp(dir / "browser.log");
  EXPECT_NE(slurp(dir / "banner").find("Connection to the live server lost"), std::string::npos)
      << slurp(dir / "banner");
  EXPECT_GE(r["connections"].get<int>(), 2) << "the page reconnected";
  EXPECT_FALSE(r["banners"]["server"].get<bool>()) << "and its banner went";
  EXPECT_TRUE(r["errors"].empty()) << r["errors"];
  EXPECT_TRUE(fs::exists(dir / "dashboard-lost.png"));
}

#if defined(VERGENCE_HIL_EXE)
// `vergence head monitor --live` against the firmware core in `vergence-hil --pty`: the page
// shows the head alone (its joints and its controller's status), no empty camera panels.
TEST(Dashboard, ChromiumDrawsTheHeadMonitorAlone) {
  const fs::path dir = outputs("monitor");
  vergence::test::HilProcess hil{VERGENCE_HIL_EXE, VERGENCE_SOURCE_DIR "/config/robot/default.yaml",
                                 60.0};
  ASSERT_FALSE(hil.pty().empty()) << hil.output();
  RunProcess monitor{
      {"head", "monitor", "--duration", "40", "--live", "127.0.0.1:0", "--serial", hil.pty()},
      dir / "monitor.err"};
  ASSERT_TRUE(monitor.started());
  const int port = monitor.dashboard_port(30s);
  ASSERT_GT(port, 0) << slurp(dir / "monitor.err");
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/";
  const std::string cmd = node("dashboard_check.mjs", "monitor " + url + " '" + dir.string() + "'",
                               dir / "browser.log");
  const int status = std::system(cmd.c_str());
  const nlohmann::json r = read_json(dir / "result.json");
  ASSERT_TRUE(r.is_object()) << slurp(dir / "browser.log");
  EXPECT_EQ(status, 0) << r.dump(1);
  EXPECT_TRUE(r["errors"].empty()) << r["errors"];
  EXPECT_GE(r["rendered"]["head"].get<int>(), 5) << r["rendered"];
  EXPECT_GE(r["rendered"]["joints"].get<int>(), 5) << r["rendered"];
  EXPECT_TRUE(r["sections"]["headOnly"].get<bool>()) << r["sections"];
  const std::string head = r.value("headText", "");
  for (const char* text : {"link up", "mode operational", "pan", "vergence R"})
    EXPECT_NE(head.find(text), std::string::npos) << text << " in: " << head;
}
#endif

TEST(Dashboard, ChromiumDrawsTheGridVehiclesMaps) {
  const fs::path dir = outputs("grid");
  // Each vehicle serves its own dashboard; the first line printed names one of them.
  RunProcess run{{"run", "--scenario", "two-vehicles-campus", "--no-record", "--out",
                  (dir / "out").string(), "--live", "127.0.0.1:0"},
                 dir / "run.err"};
  ASSERT_TRUE(run.started());
  const int port = run.dashboard_port(30s);
  ASSERT_GT(port, 0) << slurp(dir / "run.err");
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/";
  const std::string cmd =
      node("dashboard_check.mjs", "grid " + url + " '" + dir.string() + "'", dir / "browser.log");
  const int status = std::system(cmd.c_str());
  const nlohmann::json r = read_json(dir / "result.json");
  ASSERT_TRUE(r.is_object()) << slurp(dir / "browser.log");
  EXPECT_EQ(status, 0) << r.dump(1);
  EXPECT_TRUE(r["errors"].empty()) << r["errors"];
  EXPECT_GE(r["rendered"]["grid"].get<int>(), 2) << r["rendered"];
}

}  // namespace
}  // namespace vergence::app
