// Versioning within a major: a v1.1 message (one appended field) is read by a v1.0 reader,
// which ignores the extra bytes, and a v1.0 message is read by a v1.1 reader, which keeps the
// appended field's default. Both through the real codec and both framings.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "headlink/can.hpp"
#include "headlink/messages.hpp"
#include "headlink/stream.hpp"

namespace headlink {
namespace {

/// NodeStatus as a hypothetical v1.1 would declare it: one field appended.
struct NodeStatusV11 {
  static constexpr MessageInfo kInfo = NodeStatus::kInfo;
  NodeStatus base{};
  std::int16_t motor_temperature_cdeg = -27315;  // appended in 1.1; default "unknown"
  bool operator==(const NodeStatusV11&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    NodeStatus::fields(m.base, v);
    v(m.motor_temperature_cdeg, {"motor_temperature_cdeg", "0.01 °C", "hottest motor", 1});
  }
};

static_assert(min_payload_size<NodeStatusV11>() == max_payload_size<NodeStatus>());
static_assert(max_payload_size<NodeStatusV11>() == max_payload_size<NodeStatus>() + 2);

NodeStatus sample() {
  NodeStatus s;
  s.timestamp_us = 99'000'000;
  s.seq = 7;
  s.mode = NodeMode::operational;
  s.health = Health::advisory;
  s.active_faults = 1U << 4;
  s.supply_mv = 24100;
  s.temperature_cdeg = 3150;
  s.uptime_s = 99;
  return s;
}

TEST(Compatibility, OldReaderAcceptsNewerMessage) {
  NodeStatusV11 v11;
  v11.base = sample();
  v11.motor_temperature_cdeg = 4520;
  std::array<std::uint8_t, kMaxPayloadBytes> buf{};
  const auto enc = encode(v11, buf);
  ASSERT_TRUE(enc.ok());
  EXPECT_EQ(enc.value, max_payload_size<NodeStatus>() + 2);
  NodeStatus v10;
  ASSERT_EQ(decode(std::span<const std::uint8_t>(buf.data(), enc.value), v10), Error::ok);
  EXPECT_EQ(v10, sample());
}

TEST(Compatibility, NewReaderDefaultsTheAppendedField) {
  std::array<std::uint8_t, kMaxPayloadBytes> buf{};
  const auto enc = encode(sample(), buf);
  ASSERT_TRUE(enc.ok());
  NodeStatusV11 v11;
  v11.motor_temperature_cdeg = 1;  // must be replaced by the default
  ASSERT_EQ(decode(std::span<const std::uint8_t>(buf.data(), enc.value), v11), Error::ok);
  EXPECT_EQ(v11.base, sample());
  EXPECT_EQ(v11.motor_temperature_cdeg, -27315);
  // Half of the appended field is not a v1.0 message: truncated.
  EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), enc.value + 1), v11),
            Error::truncated);
}

TEST(Compatibility, AcrossBothFramings) {
  NodeStatusV11 v11;
  v11.base = sample();
  v11.motor_temperature_cdeg = 4520;
  std::array<std::uint8_t, kMaxPayloadBytes> buf{};
  const auto enc = encode(v11, buf);
  const std::span<const std::uint8_t> payload(buf.data(), enc.value);
  // CAN FD: the payload needs padding to a valid length; the padding must not reach the
  // reader as payload (it would be read as an appended field).
  for (const std::size_t mtu : {std::size_t{8}, std::size_t{64}}) {
    can::Reassembler<2> rx;
    can::PushResult last;
    ASSERT_EQ(can::send_transfer(can::CanId{can::Priority::low, 0x03, 10, 1}, 0, payload, mtu,
                                 [&](const can::Frame& f) { last = rx.push(f, 0); }),
              Error::ok);
    ASSERT_TRUE(last.complete);
    EXPECT_EQ(last.transfer.payload.size(), payload.size()) << "mtu " << mtu;
    NodeStatus v10;
    ASSERT_EQ(decode(last.transfer.payload, v10), Error::ok);
    EXPECT_EQ(v10, sample());
  }
  std::array<std::uint8_t, stream::kMaxEncodedBytes> out{};
  const auto fr = stream::encode_frame(0x03, 10, 1, payload, out);
  stream::Deframer d;
  std::size_t n =
      d.push(std::span<const std::uint8_t>(out.data(), fr.value), 0, [&](const Envelope& e) {
        NodeStatus v10;
        EXPECT_EQ(decode(e.payload, v10), Error::ok);
        EXPECT_EQ(v10, sample());
      });
  EXPECT_EQ(n, 1U);
}

TEST(Compatibility, VersionCheckOfTheHello) {
  Hello peer;
  peer.protocol_minor = 1;
  peer.schema_hash = 0x0BADF00DU;
  EXPECT_EQ(check_compatible(local_version(), version_of(peer)), Error::ok);
  peer.protocol_major = 2;
  EXPECT_EQ(check_compatible(local_version(), version_of(peer)), Error::incompatible_version);
}

}  // namespace
}  // namespace headlink
