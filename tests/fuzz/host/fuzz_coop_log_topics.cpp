// Fuzz target: the laser log of an MCAP recording (coop/log_topics.hpp) from damaged CDR — the
// LaserScan, Odometry, NavSatFix and /tf_static messages `vergence grid slam` takes from a
// recording — then
// checked and written as CARMEN, as the command does. Only CdrError and LaserLogError may come
// out: never a crash, another exception, a hang or a sanitizer report.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "vergence/coop/log_topics.hpp"
#include "vergence/topics/cdr.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace topics = vergence::topics;

template <class T>
void add(vergence::coop::LaserLogBuilder& b, const char* topic, double t,
         std::span<const std::uint8_t> bytes) {
  try {
    topics::Message m;
    m.topic = topic;
    m.stamp = topics::Time::from_seconds(t);
    m.payload = std::make_shared<const topics::Payload>(topics::cdr_decode<T>(bytes));
    b.add(m);
  } catch (const topics::CdrError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vergence::coop::LaserLogBuilder builder{"fuzz.mcap"};
  // Several messages: a kind byte (0 scan, 1 odometry, 2 fix, 3 a scan on another topic, 4
  // static transforms), a little-endian 16-bit length and that many bytes of CDR.
  std::size_t at = 0;
  double t = 0.0;
  while (at + 3 <= size) {
    const unsigned kind = data[at] % 5U;
    const std::size_t n =
        std::min<std::size_t>(size - at - 3, static_cast<std::size_t>(data[at + 1]) |
                                                 (static_cast<std::size_t>(data[at + 2]) << 8U));
    const std::span<const std::uint8_t> bytes{data + at + 3, n};
    t += 0.1;
    if (kind == 0) add<topics::LaserScan>(builder, "/scan", t, bytes);
    if (kind == 1) add<topics::Odometry>(builder, "/odom", t, bytes);
    if (kind == 2) add<topics::NavSatFix>(builder, "/gps/fix", t, bytes);
    if (kind == 3) add<topics::LaserScan>(builder, "/other_scan", t, bytes);
    if (kind == 4) add<topics::TFMessage>(builder, "/tf_static", t, bytes);
    at += 3 + n;
  }
  try {
    const vergence::grid::LaserLog log = builder.finish();
    vergence::grid::check_laser_log(log);
    (void)vergence::grid::carmen_text(log);
  } catch (const vergence::grid::LaserLogError&) {
  }
  return 0;
}
