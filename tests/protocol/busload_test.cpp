// Bus load: the frame-bit formulas against hand-counted frames, and the design limit of the
// default telemetry set (≤ 40 % of classic CAN at 1 Mbit/s), both in the library and through
// the headlink-busload executable's --json output.
#include "headlink/busload.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace headlink::busload {
namespace {

TEST(Busload, ClassicFrameBits) {
  // 8 data bytes: 118 stuffable bits, 13 fixed, at most 29 stuff bits.
  EXPECT_EQ(classic_frame_bits(8), 160U);
  EXPECT_EQ(classic_frame_bits(0), 67U + 13U);
  EXPECT_EQ(classic_frame_bits(1), 75U + 15U);
}

TEST(Busload, FdFrameBits) {
  const FdFrameBits b64 = fd_frame_bits(64);
  EXPECT_EQ(b64.nominal, 36U + 8U + 12U);
  // ESI+DLC+512 data bits (517, 129 stuff bits), SBC+CRC21 (25 + 7 fixed stuff), delimiter.
  EXPECT_EQ(b64.data, 517U + 129U + 25U + 7U + 1U);
  const FdFrameBits b8 = fd_frame_bits(8);
  EXPECT_EQ(b8.data, 69U + 17U + 21U + 6U + 1U);
}

TEST(Busload, PayloadSizesComeFromTheCatalogue) {
  EXPECT_EQ(payload_bytes(MessageId::axis_states), max_payload_size<AxisStates>());
  EXPECT_EQ(payload_bytes(MessageId::odometry), max_payload_size<Odometry>());
  EXPECT_EQ(payload_bytes(static_cast<MessageId>(0xEE)), 0U);
}

TEST(Busload, DefaultTelemetryFitsTheClassicLimit) {
  const Total t = total_load(kDefaultStreams);
  EXPECT_LE(t.classic, kClassicLoadLimit);
  EXPECT_GT(t.classic, 0.30) << "the default set is not what the formula was checked against";
  EXPECT_LT(t.fd, t.classic);
  // By hand: AxisStates is 8 full classic frames, Odometry 4, Heartbeat 1 of 5 bytes,
  // NodeStatus 3 full frames and one of 2 bytes.
  const double expected = (200.0 * (8 * 160 + 4 * 160) + 40.0 * classic_frame_bits(5) +
                           10.0 * (3 * 160 + classic_frame_bits(2))) /
                          1e6;
  EXPECT_NEAR(t.classic, expected, 1e-9);
}

TEST(Busload, DoublingTheRatesBreaksTheLimit) {
  std::array<Stream, 4> doubled = kDefaultStreams;
  for (auto& s : doubled)
    s.rate_hz *= 2;
  EXPECT_GT(total_load(doubled).classic, kClassicLoadLimit);
}

std::string run(const std::string& args) {
  const std::string cmd = std::string(HEADLINK_BUSLOAD) + " " + args;
  FILE* p = popen(cmd.c_str(), "r");
  EXPECT_NE(p, nullptr) << cmd;
  if (p == nullptr) return {};
  std::string out;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0)
    out.append(buf.data(), n);
  EXPECT_EQ(pclose(p), 0) << cmd;
  return out;
}

TEST(BusloadTool, JsonMatchesTheLibrary) {
  const auto j = nlohmann::json::parse(run("--json --check"));
  const Total t = total_load(kDefaultStreams);
  EXPECT_NEAR(j.at("classic_1mbit_load").get<double>(), t.classic, 1e-12);
  EXPECT_NEAR(j.at("fd_1m_5m_load").get<double>(), t.fd, 1e-12);
  EXPECT_LE(j.at("classic_1mbit_load").get<double>(), 0.40);
  EXPECT_EQ(j.at("streams").size(), 4U);
}

TEST(BusloadTool, TablePrintsEveryStream) {
  const std::string table = run("--capture-hz 30");
  for (const char* name : {"AxisStates", "Odometry", "Heartbeat", "NodeStatus", "CaptureEvent"}) {
    EXPECT_NE(table.find(name), std::string::npos) << name << "\n" << table;
  }
}

}  // namespace
}  // namespace headlink::busload
