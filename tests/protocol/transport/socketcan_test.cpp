// Host-side tests of the SocketCAN transport's pure parts; the transport itself is tested against
// the real kernel stack in the VM (tests/vm/vm_can_test.cpp).
#include "vergence/transport/socketcan.hpp"

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>

#include <array>

namespace vergence::transport {
namespace {

std::array<std::uint8_t, 8> data_with(std::size_t index, std::uint8_t value) {
  std::array<std::uint8_t, 8> d{};
  d[index] = value;
  return d;
}

TEST(CanErrorFrames, ControllerStatesInOrder) {
  BusState state = BusState::error_active;
  auto events = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL,
                                       data_with(1, CAN_ERR_CRTL_TX_WARNING), state);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(events[0].kind, LinkEvent::Kind::bus_state);
  EXPECT_EQ(state, BusState::error_warning);
  EXPECT_NE(events[0].detail.find("transmit error warning"), std::string::npos);

  events = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL,
                                  data_with(1, CAN_ERR_CRTL_RX_PASSIVE), state);
  EXPECT_EQ(state, BusState::error_passive);
  ASSERT_EQ(events.size(), 1U);

  // The same state again is not a new event.
  events = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL,
                                  data_with(1, CAN_ERR_CRTL_RX_PASSIVE), state);
  EXPECT_TRUE(events.empty());

  events = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {}, state);
  EXPECT_EQ(state, BusState::bus_off);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(events[0].state, BusState::bus_off);

  events = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_RESTARTED, {}, state);
  EXPECT_EQ(state, BusState::error_active);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(events[0].kind, LinkEvent::Kind::bus_restarted);

  events = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL,
                                  data_with(1, CAN_ERR_CRTL_TX_PASSIVE), state);
  events =
      decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, data_with(1, CAN_ERR_CRTL_ACTIVE), state);
  EXPECT_EQ(state, BusState::error_active);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_NE(events[0].detail.find("back to error active"), std::string::npos);
}

TEST(CanErrorFrames, BusErrorsAndOverflow) {
  BusState state = BusState::error_active;
  auto events = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_ACK, {}, state);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(events[0].kind, LinkEvent::Kind::bus_error);
  EXPECT_NE(events[0].detail.find("no ACK"), std::string::npos);

  std::array<std::uint8_t, 8> prot{};
  prot[2] = CAN_ERR_PROT_BIT;
  prot[3] = CAN_ERR_PROT_LOC_CRC_SEQ;
  events = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_PROT | CAN_ERR_CNT, prot, state);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_NE(events[0].detail.find("protocol violation"), std::string::npos);
  EXPECT_NE(events[0].detail.find("tx errors"), std::string::npos);

  events = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL,
                                  data_with(1, CAN_ERR_CRTL_RX_OVERFLOW), state);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(events[0].kind, LinkEvent::Kind::rx_overflow);
  EXPECT_EQ(state, BusState::error_active);

  events = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_TX_TIMEOUT | CAN_ERR_LOSTARB,
                                  data_with(0, 5), state);
  ASSERT_EQ(events.size(), 2U);
  EXPECT_EQ(events[0].kind, LinkEvent::Kind::tx_timeout);
  EXPECT_NE(events[1].detail.find("bit 5"), std::string::npos);
}

TEST(CanErrorFrames, ShortDataIsNotReadPastItsEnd) {
  BusState state = BusState::error_active;
  const std::array<std::uint8_t, 1> one{0};
  const auto events = decode_can_error_frame(CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_TRX, one, state);
  ASSERT_EQ(events.size(), 1U);  // the transceiver error; the controller byte is missing (0)
}

TEST(SocketCanOpen, BadNamesAreRefusedWithTheName) {
  try {
    SocketCanTransport::open("this-name-is-far-too-long-for-linux");
    FAIL();
  } catch (const LinkError& e) {
    EXPECT_NE(std::string{e.what()}.find("this-name-is-far-too-long"), std::string::npos);
  }
  // Without CAN support in the kernel the message says so; with it, it names the interface.
  try {
    SocketCanTransport::open("nocan7");
    FAIL();
  } catch (const LinkError& e) {
    const std::string text = e.what();
    EXPECT_TRUE(text.find("CAN support") != std::string::npos ||
                text.find("'nocan7'") != std::string::npos)
        << text;
  }
}

}  // namespace
}  // namespace vergence::transport
