// The live view's costs (issue 20, "Numbers"), measured against a client we did not write
// (tests/js/live_latency.mjs: @foxglove/ws-protocol's FoxgloveClient over `ws`, each message
// decoded with @foxglove/rosmsg2-serialization) on loopback.
//
// BM_LiveStereoLatency: a stereo pair of 640×480 images (bgr8, a camera's texture: OpenCV's
// sample images) published at 15 Hz on the typed stream, as the robot's capture publishes
// them, through the queued LiveSink to the server and over the WebSocket to the client:
//   latency_median_ms, latency_p95_ms = from the frame's capture (its stamp, the steady clock) to
//                       its decoded message at the client (node's hrtime: the same clock), over
//                       every image the client got (goal: median at most 50 ms);
//   server_cpu_pct    = CPU of the process over the window minus the publishing thread's own
//                       (building the messages, as a camera's driver would), in % of one core:
//                       the sink's and the server's threads (goal: at most 10 %);
//   images_sent, images_received, images_replaced = what the server wrote, what the client
//                       decoded, what a newer image replaced before it went out.
// Measured, never asserted. With VERGENCE_BENCH_BRIEF set (ctest's run), 3 s instead of 20.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>

#include "vergence/live/live_sink.hpp"
#include "vergence/live/server.hpp"
#include "vergence/topics/bus.hpp"
#include "vergence/topics/names.hpp"

namespace {

namespace live = vergence::live;
namespace topics = vergence::topics;

double cpu_s(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

double window_s() {
  return std::getenv("VERGENCE_BENCH_BRIEF") != nullptr ? 3.0 : 20.0;
}

// A 640×480 colour image with a camera's texture, shifted a little each frame.
cv::Mat camera_image(int shift) {
  cv::Mat m = cv::imread("/usr/share/doc/opencv-doc/examples/data/aloeL.jpg", cv::IMREAD_COLOR);
  if (m.empty()) m = cv::Mat(480, 640, CV_8UC3, cv::Scalar{90, 120, 150});
  cv::resize(m, m, cv::Size{660, 500});
  return m(cv::Rect{shift % 20, shift % 20, 640, 480}).clone();
}

topics::Image image_message(const cv::Mat& m, topics::Time stamp, std::string_view frame) {
  topics::Image image;
  image.header = {stamp, std::string{frame}};
  image.height = static_cast<std::uint32_t>(m.rows);
  image.width = static_cast<std::uint32_t>(m.cols);
  image.encoding = "bgr8";
  image.step = static_cast<std::uint32_t>(m.step[0]);
  image.data = topics::SharedBytes::copy_of(m.data, m.total() * m.elemSize());
  return image;
}

topics::Time steady_now() {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::steady_clock::now().time_since_epoch())
                      .count();
  topics::Time t;
  t.sec = static_cast<std::int32_t>(ns / 1'000'000'000);
  t.nanosec = static_cast<std::uint32_t>(ns % 1'000'000'000);
  return t;
}

void BM_LiveStereoLatency(benchmark::State& state) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() /
                                    ("vergence-bench-live-" + std::to_string(::getpid()) + ".json");
  const std::string js = VERGENCE_SOURCE_DIR "/tests/js/live_latency.mjs";
  const double window = window_s();
  const cv::Mat left = camera_image(0), right = camera_image(7);
  for (auto _ : state) {
    std::filesystem::remove(out);
    live::ServerOptions o;
    o.port = 0;
    auto server = std::make_shared<live::Server>(o);
    auto bus = std::make_unique<topics::Bus>();
    bus->attach_queued(std::make_shared<live::LiveSink>(server), 1024);
    // The first pair advertises the channels; then the client connects and subscribes.
    bus->publish(topics::topic::kLeftImage,
                 image_message(left, steady_now(), topics::frame::kLeftCameraOptical));
    bus->publish(topics::topic::kRightImage,
                 image_message(right, steady_now(), topics::frame::kRightCameraOptical));
    const std::string cmd = "node '" + js + "' ws://127.0.0.1:" + std::to_string(server->port()) +
                            " " + std::string{topics::topic::kLeftImage} + "," +
                            std::string{topics::topic::kRightImage} + " " +
                            std::to_string(window + 30.0) + " '" + out.string() + "'";
    std::thread client([&] { (void)std::system(cmd.c_str()); });
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds{30};
    while (server->stats().clients == 0 && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds{20});
    std::this_thread::sleep_for(std::chrono::milliseconds{500});  // its subscriptions
    const live::ServerStats before = server->stats();
    const double process_start = cpu_s(CLOCK_PROCESS_CPUTIME_ID);
    const double thread_start = cpu_s(CLOCK_THREAD_CPUTIME_ID);
    const auto start = std::chrono::steady_clock::now();
    const auto period = std::chrono::microseconds{1'000'000 / 15};
    auto next = start;
    int k = 0;
    while (std::chrono::steady_clock::now() - start < std::chrono::duration<double>{window}) {
      std::this_thread::sleep_until(next);
      next += period;
      const topics::Time stamp = steady_now();  // the capture
      bus->publish(topics::topic::kLeftImage, image_message(k % 2 == 0 ? left : right, stamp,
                                                            topics::frame::kLeftCameraOptical));
      bus->publish(topics::topic::kRightImage, image_message(k % 2 == 0 ? right : left, stamp,
                                                             topics::frame::kRightCameraOptical));
      ++k;
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double server_cpu = (cpu_s(CLOCK_PROCESS_CPUTIME_ID) - process_start) -
                              (cpu_s(CLOCK_THREAD_CPUTIME_ID) - thread_start);
    std::this_thread::sleep_for(std::chrono::milliseconds{300});  // the last ones out
    const live::ServerStats after = server->stats();
    bus.reset();     // its sink held the server too
    server.reset();  // closes the connection: the client writes what it measured and ends
    client.join();
    std::ifstream in{out};
    const nlohmann::json r = nlohmann::json::parse(in, nullptr, false);
    if (!r.is_object() || r["count"].get<int>() == 0) {
      state.SkipWithError("the client received no image (is node and tests/js installed?)");
      break;
    }
    state.SetIterationTime(wall);
    state.counters["latency_median_ms"] = r["median_ms"].get<double>();
    state.counters["latency_p95_ms"] = r["p95_ms"].get<double>();
    state.counters["latency_max_ms"] = r["max_ms"].get<double>();
    state.counters["images_published"] = 2.0 * k;
    state.counters["images_received"] = r["count"].get<double>();
    state.counters["images_sent"] = static_cast<double>(after.messages_sent - before.messages_sent);
    state.counters["images_replaced"] =
        static_cast<double>(after.messages_replaced - before.messages_replaced);
    state.counters["server_cpu_pct"] = 100.0 * server_cpu / wall;
  }
  std::filesystem::remove(out);
}
BENCHMARK(BM_LiveStereoLatency)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace
BENCHMARK_MAIN();
