#include "vergence/link/decode.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "headlink/messages.hpp"

namespace vergence::link {
namespace {

TEST(CandumpParse, ClassicAndFdLines) {
  std::string error;
  auto r = parse_candump_line("(1702569600.123456) vcan0 12345678#1122", error);
  ASSERT_TRUE(r) << error;
  EXPECT_DOUBLE_EQ(r->time_s, 1702569600.123456);
  EXPECT_EQ(r->interface, "vcan0");
  EXPECT_EQ(r->frame.id, 0x12345678U);
  EXPECT_TRUE(r->frame.extended);
  EXPECT_FALSE(r->frame.fd);
  ASSERT_EQ(r->frame.size, 2);
  EXPECT_EQ(r->frame.data[1], 0x22);
  r = parse_candump_line("(1.5) can0 123##1AABBCCDDEEFF001122334455", error);
  ASSERT_TRUE(r) << error;
  EXPECT_TRUE(r->frame.fd);
  EXPECT_TRUE(r->frame.bitrate_switch);
  EXPECT_FALSE(r->frame.extended);
  EXPECT_EQ(r->frame.size, 12U);
}

TEST(CandumpParse, ErrorsSayWhatWasWrong) {
  std::string error;
  EXPECT_FALSE(parse_candump_line("vcan0 123#00", error));
  EXPECT_NE(error.find("candump -L"), std::string::npos);
  EXPECT_FALSE(parse_candump_line("(x) vcan0 123#00", error));
  EXPECT_NE(error.find("bad timestamp"), std::string::npos);
  // Found by fuzz_link_decode: a stamp too large for microseconds in 64 bits was converted anyway.
  for (const char* stamp : {"(17000000000000000)", "(-1.0)", "(inf)", "(nan)"}) {
    EXPECT_FALSE(parse_candump_line(std::string{stamp} + " vcan0 14050A00#BB", error)) << stamp;
    EXPECT_NE(error.find("timestamp"), std::string::npos) << stamp;
  }
  EXPECT_FALSE(parse_candump_line("(1.0) vcan0 12G#00", error));
  EXPECT_NE(error.find("identifier"), std::string::npos);
  EXPECT_FALSE(parse_candump_line("(1.0) vcan0 123#0", error));
  EXPECT_NE(error.find("bad data"), std::string::npos);
  EXPECT_FALSE(parse_candump_line("(1.0) vcan0 123#001122334455667788", error));         // 9 bytes
  EXPECT_FALSE(parse_candump_line("(1.0) vcan0 123##1" + std::string(18, 'A'), error));  // FD 9
  EXPECT_NE(error.find("valid FD length"), std::string::npos);
  EXPECT_FALSE(parse_candump_line("(1.0) vcan0 123#R", error));
  EXPECT_FALSE(parse_candump_line("(1.0) vcan0", error));
}

TEST(DescribeMessage, FieldsEnumsAndErrors) {
  std::array<std::uint8_t, headlink::kMaxPayloadBytes> buf{};
  headlink::Ack ack{7, headlink::MessageId::move_axis, headlink::AckCode::not_homed, 2};
  const auto n = headlink::encode(ack, buf);
  const auto text =
      describe_message(static_cast<std::uint8_t>(headlink::MessageId::ack), {buf.data(), n.value});
  EXPECT_NE(text.find("Ack"), std::string::npos) << text;
  EXPECT_NE(text.find("code=not_homed"), std::string::npos) << text;
  EXPECT_NE(text.find("request=MoveAxis"), std::string::npos) << text;
  EXPECT_NE(text.find("tag=7"), std::string::npos) << text;
  EXPECT_EQ(describe_message(0x7E, {}), "unknown message 0x7E (0 bytes)");
  const auto bad =
      describe_message(static_cast<std::uint8_t>(headlink::MessageId::move_axis), {buf.data(), 1});
  EXPECT_NE(bad.find("decode error truncated"), std::string::npos) << bad;
}

TEST(DecodeLogs, GarbageNeverCrashes) {
  std::istringstream in{
      std::string("(1.0) vcan0 1FFFFFFF#FF\n(2.0) vcan0 00000000#\n\n(3) x 1#\n", 52)};
  const auto summary = decode_candump_log(in, [](const DecodedMessage&) {});
  EXPECT_EQ(summary.messages, 0U);
  std::istringstream bytes{std::string("\x00\x01\x02\xFF\x00\x00", 6)};
  const auto s2 = decode_stream_capture(bytes, [](const DecodedMessage&) {});
  EXPECT_EQ(s2.messages, 0U);
}

}  // namespace
}  // namespace vergence::link
