// The live server (host/live) with clients we did not write: @foxglove/ws-protocol's
// FoxgloveClient decodes every channel with @foxglove/rosmsg2-serialization from the schema the
// server advertised (tests/js/live_client.mjs); bad and stalled clients from the `ws` package
// (tests/js/live_abuse.mjs); plain HTTP and garbage over a raw socket.
#include "vergence/live/live_sink.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

namespace vergence::live {
namespace {

namespace fs = std::filesystem;
const fs::path kJs = fs::path{VERGENCE_SOURCE_DIR} / "tests" / "js";

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("vergence-live-" + std::to_string(::getpid()) + "-" + name);
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in{p};
  return nlohmann::json::parse(in, nullptr, false);
}

// Publishes an Odometry on /odom and a log line on /rosout every 50 ms until stopped.
class Publisher {
 public:
  explicit Publisher(LiveSink& sink) : thread_([this, &sink] { run(sink); }) {}
  ~Publisher() {
    stop_ = true;
    thread_.join();
  }
  int sent() const { return sent_; }

 private:
  void run(LiveSink& sink) {
    for (int k = 0; !stop_ && k < 2000; ++k) {  // bounded: 100 s at most
      topics::Odometry o;
      o.header.stamp = topics::Time::from_seconds(0.05 * k);
      o.header.frame_id = "odom";
      o.child_frame_id = "base_link";
      o.pose.pose.position.x = 0.01 * k;
      topics::Message m;
      m.topic = "/odom";
      m.stamp = o.header.stamp;
      m.payload = std::make_shared<const topics::Payload>(o);
      sink.receive(m);
      topics::Log l;
      l.stamp = o.header.stamp;
      l.level = topics::Log::kInfo;
      l.name = "test";
      l.msg = "step " + std::to_string(k);
      topics::Message lm;
      lm.topic = "/rosout";
      lm.stamp = l.stamp;
      lm.payload = std::make_shared<const topics::Payload>(l);
      sink.receive(lm);
      ++sent_;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  std::atomic<bool> stop_{false};
  std::atomic<int> sent_{0};
  std::thread thread_;
};

std::string url(const Server& s) {
  return "ws://127.0.0.1:" + std::to_string(s.port());
}

// A raw TCP exchange with the server: sends `request`, returns everything it answers until it
// closes (or 5 s pass).
std::string raw_exchange(std::uint16_t port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return "connect failed";
  }
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  (void)::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string out;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return out;
}

ServerOptions any_port() {
  ServerOptions o;
  o.port = 0;
  return o;
}

TEST(LiveServer, AFoxgloveClientDecodesEveryChannelFromTheAdvertisedSchemas) {
  auto server = std::make_shared<Server>(any_port());
  LiveSink sink{server};
  Publisher publisher{sink};
  const fs::path out = temp("client.json");
  const std::string cmd = "node '" + (kJs / "live_client.mjs").string() + "' " + url(*server) +
                          " 2.5 '" + out.string() + "' > '" + out.string() + ".log' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const nlohmann::json r = read_json(out);
  ASSERT_TRUE(r.is_object()) << out;
  EXPECT_EQ(r["serverInfo"]["name"], "vergence");
  EXPECT_TRUE(r["error"].is_null()) << r["error"];
  for (const char* topic : {"/odom", "/rosout"}) {
    SCOPED_TRACE(topic);
    ASSERT_TRUE(r["channels"].contains(topic)) << r.dump(1);
    const auto& c = r["channels"][topic];
    EXPECT_EQ(c["encoding"], "cdr");
    EXPECT_GE(c["count"].get<int>(), 25) << "20 Hz for 2.5 s";
    EXPECT_EQ(c["decoded"], c["count"]);
    EXPECT_TRUE(c["errors"].empty()) << c["errors"];
  }
  EXPECT_EQ(r["channels"]["/odom"]["schemaName"], "nav_msgs/msg/Odometry");
  EXPECT_EQ(r["channels"]["/odom"]["first"]["child_frame_id"], "base_link");
  EXPECT_EQ(r["channels"]["/rosout"]["first"]["name"], "test");
  EXPECT_GE(server->stats().messages_sent, 50U);
  EXPECT_EQ(server->stats().connections, 1U);
}

TEST(LiveServer, GarbageIsAnsweredWithStatusMessagesOrACloseAndTheServerGoesOn) {
  auto server = std::make_shared<Server>(any_port());
  LiveSink sink{server};
  Publisher publisher{sink};
  // Not HTTP at all: closed without an answer. Plain HTTP: a page saying what this is. An
  // upgrade without the foxglove subprotocol: 400.
  EXPECT_EQ(raw_exchange(server->port(), std::string(3000, '\x01') + "\r\n\r\n").rfind("HTTP", 0),
            std::string::npos);
  const std::string page = raw_exchange(server->port(), "GET / HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(page.rfind("HTTP/1.1 200", 0), 0U) << page;
  EXPECT_NE(page.find("foxglove.websocket.v1"), std::string::npos);
  const std::string refused = raw_exchange(
      server->port(),
      "GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n");
  EXPECT_EQ(refused.rfind("HTTP/1.1 400", 0), 0U) << refused;
  // Bad JSON, an unknown op, a bad subscription, a binary frame, an unknown unsubscription: one
  // status each; a frame over max_frame_bytes closes the connection with 1009.
  const fs::path out = temp("garbage.json");
  const std::string cmd = "node '" + (kJs / "live_abuse.mjs").string() + "' garbage " +
                          url(*server) + " '" + out.string() + "' > '" + out.string() +
                          ".log' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const nlohmann::json r = read_json(out);
  ASSERT_TRUE(r.is_object());
  ASSERT_EQ(r["statuses"].size(), 5U) << r.dump(1);
  EXPECT_NE(r["statuses"][0]["message"].get<std::string>().find("not a JSON object"),
            std::string::npos);
  EXPECT_NE(r["statuses"][1]["message"].get<std::string>().find("\"fly\""), std::string::npos);
  EXPECT_EQ(r["statuses"][2]["level"], 2);
  EXPECT_NE(r["statuses"][3]["message"].get<std::string>().find("binary"), std::string::npos);
  EXPECT_EQ(r["statuses"][4]["level"], 1);
  EXPECT_EQ(r["closeCode"], 1009) << r.dump(1);
  // And a well-behaved client is still served.
  const fs::path good = temp("after-garbage.json");
  const std::string client = "node '" + (kJs / "live_client.mjs").string() + "' " + url(*server) +
                             " 1 '" + good.string() + "' > /dev/null 2>&1";
  ASSERT_EQ(std::system(client.c_str()), 0);
  EXPECT_GE(read_json(good)["channels"]["/odom"]["count"].get<int>(), 5);
}

// A client that subscribes and then reads nothing is dropped after stall_timeout_s; the others
// go on receiving, and the publisher is never held up.
TEST(LiveServer, AClientThatReadsNothingIsDroppedAndTheOthersGoOn) {
  ServerOptions o = any_port();
  o.stall_timeout_s = 1.0;
  auto server = std::make_shared<Server>(o);
  LiveSink sink{server};
  // Large messages, so that the stalled client's socket buffers fill within the timeout.
  struct Big {
    LiveSink& sink;
    std::atomic<bool> stop{false};
    std::thread thread{[this] {
      topics::Log l;
      l.msg = std::string(256 * 1024, 'x');
      for (int k = 0; !stop && k < 4000; ++k) {  // bounded: 40 s at most
        topics::Message m;
        m.topic = "/big";
        m.stamp = topics::Time::from_seconds(0.01 * k);
        m.payload = std::make_shared<const topics::Payload>(l);
        sink.receive(m);
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }};
    ~Big() {
      stop = true;
      thread.join();
    }
  };
  Big big{sink};
  const std::string stall = "node '" + (kJs / "live_abuse.mjs").string() + "' stall " +
                            url(*server) + " 6 > /dev/null 2>&1 &";
  ASSERT_EQ(std::system(stall.c_str()), 0);
  const fs::path out = temp("beside-stall.json");
  const std::string client = "node '" + (kJs / "live_client.mjs").string() + "' " + url(*server) +
                             " 4 '" + out.string() + "' > /dev/null 2>&1";
  ASSERT_EQ(std::system(client.c_str()), 0);
  EXPECT_EQ(server->stats().dropped_stalled, 1U);
  const nlohmann::json r = read_json(out);
  EXPECT_GE(r["channels"]["/big"]["count"].get<int>(), 20) << "the good client kept receiving";
  EXPECT_GT(server->stats().messages_replaced, 0U) << "the stalled one's slot was replaced";
}

TEST(LiveServer, AnAddressInUseIsAnErrorNamingIt) {
  Server first{any_port()};
  ServerOptions o;
  o.port = first.port();
  try {
    Server second{o};
    FAIL() << "two servers on one port";
  } catch (const ServerError& e) {
    EXPECT_NE(std::string{e.what()}.find("127.0.0.1:" + std::to_string(first.port())),
              std::string::npos)
        << e.what();
  }
  o.address = "not-an-address";
  EXPECT_THROW(Server{o}, ServerError);
}

}  // namespace
}  // namespace vergence::live
