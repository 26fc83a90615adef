// The dashboard page (host/live/www) in headless chromium (tests/js/dashboard_check.mjs, mode
// head) against a live server fed by this test: the head controller's status
// (vergence_msgs/msg/HeadStatus, its ros2msg schema as the robot's will advertise it, the CDR
// written here), /joint_states and /rosout through the LiveSink. The page must show the
// controller's mode, faults and link statistics, the banner when the link goes (link_up false)
// and again on a /rosout ERROR line, and go on drawing although some channels are of a type the
// page does not know or changed (their messages cannot be decoded, or are not shown). And a grid
// vehicles' run (two-vehicles-campus's topics, through the LiveSink): the page shows their local
// and merged maps and the moving objects instead of the cameras.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "vergence/live/live_sink.hpp"

namespace vergence::live {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// The schema of /head/status as ros2msg text, comments and all.
constexpr const char* kHeadStatusSchema =
    "std_msgs/Header header\n"
    "bool link_up                    # a frame came from the head controller within its offline "
    "time\n"
    "float64 silent_s                # seconds since the last frame from the head controller\n"
    "string node_mode                # NodeMode name: booting, operational, fault, ...\n"
    "string health                   # nominal, warning, error, ...\n"
    "string[] active_faults          # the node's active FaultCode names\n"
    "string[] axis_names\n"
    "string[] axis_modes\n"
    "string[] axis_faults\n"
    "float64[] measured_position     # rad, per axis\n"
    "float64[] commanded_position    # rad, per axis; NaN when none yet\n"
    "uint64 frames_sent\n"
    "uint64 frames_received\n"
    "uint64 decode_errors\n"
    "uint64 telemetry_lost\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "builtin_interfaces/Time stamp\n"
    "string frame_id\n"
    "================================================================================\n"
    "MSG: builtin_interfaces/Time\n"
    "int32 sec\n"
    "uint32 nanosec\n";

// Plain CDR, little-endian, as a ROS 2 writer puts it out: the encapsulation header, then each
// value aligned to its size from after the header.
class Cdr {
 public:
  template <class T>
  void put(T v) {
    while ((bytes_.size() - 4) % sizeof(T) != 0)
      bytes_.push_back(0);
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof v);
    bytes_.insert(bytes_.end(), raw, raw + sizeof v);
  }
  void string(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
  }
  void strings(const std::vector<std::string>& list) {
    put(static_cast<std::uint32_t>(list.size()));
    for (const auto& s : list)
      string(s);
  }
  void doubles(const std::vector<double>& list) {
    put(static_cast<std::uint32_t>(list.size()));
    for (const double v : list)
      put(v);
  }
  std::shared_ptr<const std::vector<std::uint8_t>> done() {
    return std::make_shared<const std::vector<std::uint8_t>>(bytes_);
  }

 private:
  std::vector<std::uint8_t> bytes_{0x00, 0x01, 0x00, 0x00};
};

const std::vector<std::string> kAxes{"head_pan", "head_elevation", "head_vergence_left",
                                     "head_vergence_right"};

struct HeadState {
  bool link_up = true;
  double silent_s = 0.01;
  std::uint64_t frames = 0;
};

std::shared_ptr<const std::vector<std::uint8_t>> head_status(double t, const HeadState& h,
                                                             const std::vector<double>& measured,
                                                             const std::vector<double>& commanded) {
  Cdr c;
  c.put(static_cast<std::int32_t>(std::floor(t)));
  c.put(static_cast<std::uint32_t>((t - std::floor(t)) * 1e9));
  c.string("");
  c.put(static_cast<std::uint8_t>(h.link_up ? 1 : 0));
  c.put(h.silent_s);
  c.string("operational");
  c.string("warning");
  c.strings({"vergence_left_over_temperature"});
  c.strings(kAxes);
  c.strings({"holding", "moving", "holding", "fault"});
  c.strings({"", "", "", "over temperature, encoder"});
  c.doubles(measured);
  c.doubles(commanded);
  c.put(h.frames);
  c.put(h.frames - 3);
  c.put(std::uint64_t{2});
  c.put(std::uint64_t{1});
  return c.done();
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path{VERGENCE_BINARY_DIR} / "tests" / "host" / "live" / "dashboard" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

bool wait_for_file(const fs::path& p, std::chrono::seconds within) {
  const auto deadline = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(p)) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

std::string slurp(const fs::path& p) {
  std::ifstream in{p};
  return {std::istreambuf_iterator<char>{in}, std::istreambuf_iterator<char>{}};
}

TEST(Dashboard, ShowsTheHeadControllersStatusItsLinkLossAndSurvivesChangedTypes) {
  const fs::path dir = scratch("head");
  ServerOptions o;
  o.port = 0;
  o.www_root = fs::path{VERGENCE_SOURCE_DIR} / "host" / "live" / "www";
  auto server = std::make_shared<Server>(o);
  LiveSink sink{server};
  const std::uint32_t status =
      server->advertise("/head/status", "vergence_msgs/msg/HeadStatus", kHeadStatusSchema);
  // Channels of a known topic with another type or a changed schema, one whose schema is not
  // ros2msg text at all, and one the page has never heard of.
  const std::uint32_t changed =
      server->advertise("/slam/step", "vergence_msgs/msg/ActiveStep", "float64 only_this\n");
  const std::uint32_t other_type =
      server->advertise("/camera/left/image_raw", "sensor_msgs/msg/CompressedImage", "string x\n");
  const std::uint32_t broken =
      server->advertise("/run/info", "vergence_msgs/msg/RunInfo", "%% not a schema %%\n");
  const std::uint32_t unknown = server->advertise("/somewhere/else", "pkg/msg/Thing", "int8 a\n");

  enum Phase { kUp, kLost, kBack, kError };
  std::atomic<int> phase{kUp};
  std::atomic<bool> stop{false};
  std::thread publisher{[&] {
    HeadState h;
    for (int k = 0; !stop && k < 1200; ++k) {  // 10 Hz, 120 s at most
      const double t = 0.1 * k;
      const std::uint64_t ns = static_cast<std::uint64_t>(std::llround(t * 1e9));
      std::vector<double> measured, commanded;
      for (std::size_t a = 0; a < kAxes.size(); ++a) {
        const double target = (k / 20) % 2 == 0 ? 0.4 - 0.1 * static_cast<double>(a) : -0.3;
        commanded.push_back(target);
        measured.push_back(target * (1.0 - std::exp(-0.3 * (k % 20))));
      }
      commanded[3] = std::nan("");  // no command sent yet to this axis
      topics::JointState js;
      js.header.stamp = topics::Time::from_seconds(t);
      for (std::size_t a = 0; a < kAxes.size(); ++a) {
        js.name.push_back(kAxes[a]);
        js.position.push_back(measured[a]);
      }
      topics::Message m;
      m.topic = "/joint_states";
      m.stamp = js.header.stamp;
      m.payload = std::make_shared<const topics::Payload>(js);
      sink.receive(m);
      const int p = phase;
      h.frames += 10;
      h.link_up = p != kLost;
      h.silent_s = p == kLost ? h.silent_s + 0.1 : 0.01;
      if (p != kError) server->publish(status, ns, head_status(t, h, measured, commanded));
      if (p == kError && k % 10 == 0) {
        topics::Log l;
        l.stamp = topics::Time::from_seconds(t);
        l.level = topics::Log::kError;
        l.name = "vergence.run";
        l.msg = "the head controller was lost at t = " + std::to_string(k / 10) + " s";
        topics::Message lm;
        lm.topic = "/rosout";
        lm.stamp = l.stamp;
        lm.payload = std::make_shared<const topics::Payload>(l);
        sink.receive(lm);
      }
      const auto garbage = std::make_shared<const std::vector<std::uint8_t>>(
          std::vector<std::uint8_t>{0x00, 0x01, 0x00, 0x00, 0x07});
      server->publish(changed, ns, garbage);
      server->publish(other_type, ns, garbage);
      server->publish(broken, ns, garbage);
      server->publish(unknown, ns, garbage);
      std::this_thread::sleep_for(100ms);
    }
  }};
  const std::string url = "http://127.0.0.1:" + std::to_string(server->port()) + "/";
  const std::string cmd =
      "node '" + (fs::path{VERGENCE_SOURCE_DIR} / "tests/js/dashboard_check.mjs").string() +
      "' head " + url + " '" + dir.string() + "' --settle 1 > '" + (dir / "browser.log").string() +
      "' 2>&1";
  int browser_status = -1;
  std::thread browser{[&] { browser_status = std::system(cmd.c_str()); }};
  if (wait_for_file(dir / "ready", 60s)) phase = kLost;
  if (wait_for_file(dir / "head-lost", 30s)) phase = kBack;
  if (wait_for_file(dir / "head-back", 30s)) phase = kError;
  browser.join();
  stop = true;
  publisher.join();

  std::ifstream in{dir / "result.json"};
  const nlohmann::json r = nlohmann::json::parse(in, nullptr, false);
  ASSERT_TRUE(r.is_object()) << slurp(dir / "browser.log");
  EXPECT_EQ(browser_status, 0) << r.dump(1) << "\n" << slurp(dir / "browser.log");
  EXPECT_TRUE(r["ok"].get<bool>()) << r.dump(1);
  EXPECT_TRUE(r["errors"].empty()) << r["errors"];
  // The status as the page shows it.
  const std::string head = r.value("headText", "");
  for (const char* text :
       {"link up", "operational", "warning", "vergence_left_over_temperature",
        "over temperature, encoder", "fault", "holding", "decode errors 2", "telemetry lost 1"}) {
    EXPECT_NE(head.find(text), std::string::npos) << text << " in: " << head;
  }
  EXPECT_NE(r.value("headLostBanner", "").find("Link to the head controller lost"),
            std::string::npos)
      << r.dump(1);
  EXPECT_NE(r.value("headLostText", "").find("link lost"), std::string::npos) << r.dump(1);
  EXPECT_NE(r.value("errorBanner", "").find("the head controller was lost at t ="),
            std::string::npos)
      << r.dump(1);
  // It went on drawing although the changed channels' messages could not be decoded.
  EXPECT_GE(r["rendered"]["head"].get<int>(), 10) << r["rendered"];
  EXPECT_GE(r["rendered"]["joints"].get<int>(), 10) << r["rendered"];
  EXPECT_GE(r["decodeErrors"].get<int>(), 1) << "the changed /slam/step";
  EXPECT_EQ(r["handlerErrors"], 0);
  EXPECT_EQ(r["rendered"]["images"], 0) << "a CompressedImage on the camera's topic is not drawn";
  EXPECT_EQ(r["rendered"]["map"], 0) << "nor a /slam/step nor a /run/info that do not decode";
}

// A vehicle's local map: walls around a courtyard, what the scans have seen so far free, the
// rest unknown; cells of `resolution_m`, the origin at (-10, -8) m.
topics::OccupancyGrid courtyard(double t, float resolution_m, std::uint32_t width,
                                std::uint32_t height) {
  topics::OccupancyGrid g;
  g.header.stamp = topics::Time::from_seconds(t);
  g.header.frame_id = "a/local_map";
  g.info.resolution = resolution_m;
  g.info.width = width;
  g.info.height = height;
  g.info.origin.position.x = -10.0;
  g.info.origin.position.y = -8.0;
  g.data.assign(static_cast<std::size_t>(width) * height, -1);
  const auto seen = static_cast<std::uint32_t>(std::min<double>(width, 20 + 10 * t));
  for (std::uint32_t row = 0; row < height; ++row) {
    for (std::uint32_t col = 0; col < seen; ++col) {
      const bool wall = row < 2 || row + 2 >= height || col < 2 || col + 2 >= width ||
                        (col > width / 2 && col < width / 2 + 3 && row < height / 2);
      g.data[row * width + col] = static_cast<std::int8_t>(wall ? 100 : (col % 17 == 0 ? 40 : 0));
    }
  }
  return g;
}

topics::Marker box_marker(const std::string& ns, int id, double x, double y) {
  topics::Marker m;
  m.header.frame_id = "a/local_map";
  m.ns = ns;
  m.id = id;
  m.type = topics::Marker::kCube;
  m.pose.position.x = x;
  m.pose.position.y = y;
  m.scale.x = 0.8;
  m.scale.y = 0.6;
  m.scale.z = 1.7;
  m.color.r = 1.0F;
  m.color.a = 1.0F;
  return m;
}

TEST(Dashboard, ShowsTheGridVehiclesLocalAndMergedMapsAndMovingObjects) {
  const fs::path dir = scratch("grid");
  ServerOptions o;
  o.port = 0;
  o.www_root = fs::path{VERGENCE_SOURCE_DIR} / "host" / "live" / "www";
  auto server = std::make_shared<Server>(o);
  LiveSink sink{server};
  const auto send = [&sink](const std::string& topic, double t, topics::Payload payload) {
    topics::Message m;
    m.topic = topic;
    m.stamp = topics::Time::from_seconds(t);
    m.payload = std::make_shared<const topics::Payload>(std::move(payload));
    sink.receive(m);
  };
  std::atomic<bool> stop{false};
  std::thread publisher{[&] {
    for (int k = 0; !stop && k < 600; ++k) {  // 5 Hz, 120 s at most
      const double t = 0.2 * k;
      for (const char* name : {"a", "b"}) {
        const std::string n = name;
        send("/" + n + "/local_map", t, courtyard(t, 0.1F, 200, 160));
        topics::MarkerArray objects;
        objects.markers.push_back(box_marker("own", 0, -6.0 + 0.5 * t, 2.0));
        objects.markers.push_back(box_marker("fused", 1, 3.0, -4.0 + 0.3 * t));
        send("/" + n + "/moving_objects", t, objects);
        topics::VehicleStep step;
        step.header.stamp = topics::Time::from_seconds(t);
        step.t_s = t;
        step.local.x = -8.0 + 0.4 * t;
        step.local.y = -5.0 + 0.2 * t;
        step.local.theta = 0.45;
        send("/" + n + "/step", t, step);
        if (k >= 5 && n == "a") send("/a/merged_map", t, courtyard(30.0, 0.1F, 200, 160));
      }
      std::this_thread::sleep_for(200ms);
    }
  }};
  const std::string url = "http://127.0.0.1:" + std::to_string(server->port()) + "/";
  const std::string cmd =
      "node '" + (fs::path{VERGENCE_SOURCE_DIR} / "tests/js/dashboard_check.mjs").string() +
      "' grid " + url + " '" + dir.string() + "' --settle 2 > '" + (dir / "browser.log").string() +
      "' 2>&1";
  const int browser_status = std::system(cmd.c_str());
  stop = true;
  publisher.join();
  std::ifstream in{dir / "result.json"};
  const nlohmann::json r = nlohmann::json::parse(in, nullptr, false);
  ASSERT_TRUE(r.is_object()) << slurp(dir / "browser.log");
  EXPECT_EQ(browser_status, 0) << r.dump(1) << "\n" << slurp(dir / "browser.log");
  EXPECT_TRUE(r["errors"].empty()) << r["errors"];
  EXPECT_GE(r["rendered"]["grid"].get<int>(), 5) << r["rendered"];
  EXPECT_TRUE(r["sections"]["grid"].get<bool>()) << r["sections"];
  EXPECT_FALSE(r["sections"]["vision"].get<bool>()) << "no camera in a grid run: " << r["sections"];
  EXPECT_EQ(r["decodeErrors"], 0);
  EXPECT_EQ(r["handlerErrors"], 0);
}

}  // namespace
}  // namespace vergence::live
