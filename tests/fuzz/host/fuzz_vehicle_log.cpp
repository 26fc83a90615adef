// Fuzz target: a grid vehicle's recorded inputs and exchanges (/<name>/input VehicleInput,
// /<name>/peer_exchange PeerExchange) as CDR from a damaged recording, taken by the replay's
// VehicleLog and then consumed as a replay would: every scan, fix and increment, every exchange
// at its recorded time. Only VehicleLogError or CdrError may come out: never a crash, another
// exception, a hang or a sanitizer report. A damaged sample inside an exchange is left out.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "vergence/coop/vehicle_log.hpp"
#include "vergence/topics/cdr.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace coop = vergence::coop;
namespace topics = vergence::topics;

template <class T>
void add(coop::VehicleLog& log, const char* topic, std::span<const std::uint8_t> bytes) {
  try {
    topics::Message m;
    m.topic = topic;
    m.payload = std::make_shared<const topics::Payload>(topics::cdr_decode<T>(bytes));
    log.add(m);
  } catch (const topics::CdrError&) {
  } catch (const coop::VehicleLogError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto log = std::make_shared<coop::VehicleLog>("a");
  // The input holds several messages: each a kind byte (bit 0: an exchange, else an input), a
  // little-endian 16-bit length and that many bytes of CDR.
  std::size_t at = 0;
  while (at + 3 <= size) {
    const bool exchange = (data[at] & 1U) != 0;
    const std::size_t n =
        std::min<std::size_t>(size - at - 3, static_cast<std::size_t>(data[at + 1]) |
                                                 (static_cast<std::size_t>(data[at + 2]) << 8U));
    const std::span<const std::uint8_t> bytes{data + at + 3, n};
    if (exchange) {
      add<topics::PeerExchange>(*log, "/a/peer_exchange", bytes);
    } else {
      add<topics::VehicleInput>(*log, "/a/input", bytes);
    }
    at += 3 + n;
  }
  coop::LoggedInputs in{log};
  try {
    (void)in.odometry().initial_heading_rad();
  } catch (const coop::VehicleLogError&) {
  }
  while (const auto scan = in.scans().next()) {
    try {
      (void)in.odometry().increment_to(scan->time_s);
    } catch (const coop::VehicleLogError&) {
    }
  }
  while (in.gps().next()) {
  }
  coop::ReplayPeerLink link{log, "run_a", "run_b", [](const std::string&) {}};
  for (std::size_t i = 0; i < log->exchanges() + 1; ++i) {
    try {
      (void)link.receive(0.5 * static_cast<double>(i + 1), true, {});
    } catch (const coop::VehicleLogError&) {
    }
  }
  return 0;
}
