// The catalogue: every message round-trips over random values, sizes stay inside their pins,
// and every malformed payload is refused with the right typed error.
#include "headlink/messages.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "headlink/crc.hpp"
#include "random_message.hpp"

namespace headlink {
namespace {

using testing::random_message;

template <class... Ms, class F>
void for_each_message(MessageList<Ms...> /*list*/, F&& f) {
  (f(Ms{}), ...);
}

TEST(Crc, CheckValues) {
  const std::array<std::uint8_t, 9> digits{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc32(digits), 0xCBF43926U);
  EXPECT_EQ(crc16(digits), 0x29B1U);
  Crc32 parts;
  parts.update(std::span(digits).first(4));
  parts.update(std::span(digits).subspan(4));
  EXPECT_EQ(parts.value(), 0xCBF43926U);
}

TEST(Messages, RoundTripRandomValues) {
  std::mt19937_64 rng(20261214);
  for_each_message(Catalogue{}, [&]<class M>(const M& /*tag*/) {
    for (int i = 0; i < 500; ++i) {
      const M m = random_message<M>(rng);
      std::array<std::uint8_t, kMaxPayloadBytes> buf{};
      const auto enc = encode(m, buf);
      ASSERT_TRUE(enc.ok()) << M::kInfo.name;
      EXPECT_GE(enc.value, min_payload_size<M>()) << M::kInfo.name;
      EXPECT_LE(enc.value, max_payload_size<M>()) << M::kInfo.name;
      M back{};
      ASSERT_EQ(decode(std::span<const std::uint8_t>(buf.data(), enc.value), back), Error::ok)
          << M::kInfo.name;
      EXPECT_EQ(back, m) << M::kInfo.name;
    }
  });
}

TEST(Messages, LittleEndianFieldByField) {
  MoveAxis m;
  m.tag = 0x0102;
  m.axis = AxisId::vergence_left;
  m.target = -2;
  m.max_velocity = 0x11223344;
  m.max_acceleration = 0;
  std::array<std::uint8_t, 32> buf{};
  const auto enc = encode(m, buf);
  ASSERT_TRUE(enc.ok());
  const std::vector<std::uint8_t> expected{0x02, 0x01, 0x02, 0xFE, 0xFF, 0xFF, 0xFF, 0x44,
                                           0x33, 0x22, 0x11, 0x00, 0x00, 0x00, 0x00};
  EXPECT_EQ(std::vector<std::uint8_t>(buf.begin(), buf.begin() + static_cast<long>(enc.value)),
            expected);
}

TEST(Messages, EveryShorterPayloadIsTruncated) {
  std::mt19937_64 rng(7);
  for_each_message(Catalogue{}, [&]<class M>(const M& /*tag*/) {
    const M m = random_message<M>(rng);
    std::array<std::uint8_t, kMaxPayloadBytes> buf{};
    const auto enc = encode(m, buf);
    ASSERT_TRUE(enc.ok());
    for (std::size_t n = 0; n < min_payload_size<M>(); ++n) {
      M back{};
      EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), n), back), Error::truncated)
          << M::kInfo.name << " with " << n << " bytes";
    }
  });
}

TEST(Messages, LongerPayloadFromNewerMinorIsAccepted) {
  Odometry m;
  m.seq = 7;
  m.x_um = -123456;
  std::array<std::uint8_t, kMaxPayloadBytes> buf{};
  const auto enc = encode(m, buf);
  ASSERT_TRUE(enc.ok());
  buf[enc.value] = 0xAB;  // a field appended by a later minor version
  buf[enc.value + 1] = 0xCD;
  Odometry back;
  ASSERT_EQ(decode(std::span<const std::uint8_t>(buf.data(), enc.value + 2), back), Error::ok);
  EXPECT_EQ(back, m);
}

TEST(Messages, OverlongPayloadIsTooLong) {
  std::array<std::uint8_t, kMaxPayloadBytes + 1> buf{};
  Heartbeat hb;
  EXPECT_EQ(decode(buf, hb), Error::too_long);
}

TEST(Messages, EncodeIntoSmallBufferIsTooLong) {
  std::array<std::uint8_t, 3> buf{};
  EXPECT_EQ(encode(Heartbeat{}, buf).error, Error::too_long);
}

TEST(Messages, OutOfRangeFieldsAreRefused) {
  MoveAxis m;
  std::array<std::uint8_t, kMaxPayloadBytes> buf{};
  const auto enc = encode(m, buf);
  ASSERT_TRUE(enc.ok());
  buf[2] = 6;  // AxisId has six values
  MoveAxis back;
  back.tag = 99;
  EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), enc.value), back),
            Error::out_of_range);
  EXPECT_EQ(back.tag, 99) << "output must be untouched on error";

  EnableAxes e;
  const auto enc2 = encode(e, buf);
  buf[3] = 2;  // bool
  EnableAxes eb;
  EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), enc2.value), eb), Error::out_of_range);

  BootWrite w;
  const auto enc3 = encode(w, buf);
  ASSERT_EQ(enc3.value, 7U);
  buf[6] = kBootChunkBytes + 1;  // longer than the chunk capacity
  BootWrite wb;
  EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), kMaxPayloadBytes), wb),
            Error::out_of_range);
  buf[6] = 10;  // claims 10 bytes, none follow
  EXPECT_EQ(decode(std::span<const std::uint8_t>(buf.data(), 7), wb), Error::truncated);
}

TEST(Messages, AckCarriesIdsUnknownToTheCatalogue) {
  Ack a;
  a.request = static_cast<MessageId>(0xEE);
  a.code = AckCode::unknown_message;
  std::array<std::uint8_t, 8> buf{};
  const auto enc = encode(a, buf);
  Ack back;
  ASSERT_EQ(decode(std::span<const std::uint8_t>(buf.data(), enc.value), back), Error::ok);
  EXPECT_EQ(back, a);
}

struct Visitor {
  std::uint32_t& seen;
  int& others;
  void operator()(const Heartbeat& m) const { seen = m.seq; }
  void operator()(const auto& /*m*/) const { ++others; }
};

TEST(Dispatch, CallsTheOverloadOfTheMessage) {
  Heartbeat hb;
  hb.seq = 0xDEADBEEF;
  std::array<std::uint8_t, 8> buf{};
  const auto enc = encode(hb, buf);
  std::uint32_t seen = 0;
  int others = 0;
  EXPECT_EQ(dispatch(MessageId::heartbeat, std::span<const std::uint8_t>(buf.data(), enc.value),
                     Visitor{seen, others}),
            Error::ok);
  EXPECT_EQ(seen, 0xDEADBEEFU);
  EXPECT_EQ(others, 0);
  EXPECT_EQ(dispatch(std::uint8_t{0xEE}, buf, Visitor{seen, others}), Error::unknown_message);
  EXPECT_EQ(dispatch(MessageId::odometry, std::span<const std::uint8_t>(buf.data(), 3),
                     Visitor{seen, others}),
            Error::truncated);
  EXPECT_EQ(others, 0);
}

TEST(Dispatch, EveryCatalogueIdIsKnown) {
  for_each_message(Catalogue{}, [&]<class M>(const M& /*tag*/) {
    const MessageInfo* info = find_message(static_cast<std::uint8_t>(M::kInfo.id));
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->name, M::kInfo.name);
  });
  EXPECT_FALSE(is_known_message(0x00));
  EXPECT_FALSE(is_known_message(0xFF));
}

TEST(Counters, CountEachKind) {
  ErrorCounters c;
  c.count(Error::ok);
  c.count(Error::bad_crc);
  c.count(Error::bad_crc);
  c.count(Error::truncated);
  EXPECT_EQ(c[Error::bad_crc], 2U);
  EXPECT_EQ(c[Error::truncated], 1U);
  EXPECT_EQ(c[Error::ok], 1U);
  EXPECT_EQ(c.errors(), 3U);
  EXPECT_EQ(to_string(Error::wrong_destination), "wrong_destination");
}

TEST(Versions, MajorMismatchNamesBothVersionsAndWhatToDo) {
  const VersionInfo host{1, 0, kSchemaHash};
  const VersionInfo node{2, 1, 0x12345678U};
  EXPECT_EQ(check_compatible(host, node), Error::incompatible_version);
  const std::string text(describe_mismatch(host, node).view());
  EXPECT_NE(text.find("2.1"), std::string::npos) << text;
  EXPECT_NE(text.find("1.0"), std::string::npos) << text;
  EXPECT_NE(text.find("update"), std::string::npos) << text;

  const std::string older(describe_mismatch(VersionInfo{2, 0, 1}, VersionInfo{1, 4, 2}).view());
  EXPECT_NE(older.find("vergence flash"), std::string::npos) << older;
  EXPECT_NE(older.find("1.4"), std::string::npos) << older;
}

TEST(Versions, SameVersionDifferentCatalogueIsSchemaMismatch) {
  const VersionInfo host = local_version();
  VersionInfo node = host;
  node.schema_hash ^= 1U;
  EXPECT_EQ(check_compatible(host, node), Error::schema_mismatch);
  const std::string text(describe_mismatch(host, node).view());
  EXPECT_NE(text.find("catalogues differ"), std::string::npos) << text;
  EXPECT_NE(text.find("1.0"), std::string::npos) << text;
}

TEST(Versions, NewerMinorIsCompatible) {
  const VersionInfo host{1, 0, kSchemaHash};
  const VersionInfo node{1, 1, 0xABCDEF01U};
  EXPECT_EQ(check_compatible(host, node), Error::ok);
  EXPECT_EQ(check_compatible(node, host), Error::ok);
}

TEST(Versions, SchemaHashIsFromTheCatalogue) {
  EXPECT_NE(kSchemaHash, 0U);
  const Hello h = local_hello();
  EXPECT_EQ(h.protocol_major, kProtocolMajor);
  EXPECT_EQ(h.schema_hash, kSchemaHash);
  EXPECT_EQ(check_compatible(local_version(), version_of(h)), Error::ok);
}

}  // namespace
}  // namespace headlink
