// The bootloader's headlink server (firmware/boot/server.hpp): what it answers and when it
// asks for the reset that starts a verified application.
#include "vergence/boot/server.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "headlink/crc.hpp"
#include "headlink/sha256.hpp"
#include "sim_flash.hpp"
#include "test_image.hpp"

namespace {

using headlink::BootError;
using headlink::MessageId;
using vergence::boot::SectorSpan;
using vergence::boot::Server;
using vergence::boot::Updater;
using vergence::boot::UpdaterConfig;
using namespace vergence::boot::test;

constexpr SectorSpan kSectors[] = {{0x0801'0000u, 64u * 1024u}, {0x0802'0000u, 128u * 1024u}};

struct Recorder final : vergence::boot::ReplySink {
  std::vector<headlink::Hello> hellos;
  std::vector<headlink::BootAck> boot_acks;
  std::vector<headlink::Ack> acks;
  std::vector<headlink::NodeStatus> statuses;
  void send(const headlink::Hello& m) override { hellos.push_back(m); }
  void send(const headlink::BootAck& m) override { boot_acks.push_back(m); }
  void send(const headlink::Ack& m) override { acks.push_back(m); }
  void send(const headlink::NodeStatus& m) override { statuses.push_back(m); }
};

template <class M>
std::vector<std::uint8_t> wire(const M& m) {
  std::vector<std::uint8_t> out(headlink::max_payload_size<M>());
  const auto n = headlink::encode(m, out);
  EXPECT_TRUE(n.ok());
  out.resize(n.value);
  return out;
}

class ServerTest : public ::testing::Test {
 protected:
  static headlink::Hello bootloader_hello() {
    headlink::Hello h;
    h.firmware_major = 4;
    h.node_id = 10;
    return h;
  }
  template <class M>
  void deliver(const M& m, std::uint64_t now_us = 0) {
    const auto bytes = wire(m);
    server_.handle(static_cast<std::uint8_t>(M::kInfo.id), bytes, now_us);
  }
  // A whole update through the server, as a host sends it.
  void update(const std::vector<std::uint8_t>& img) {
    headlink::BootErase e;
    e.image_size = static_cast<std::uint32_t>(img.size());
    deliver(e);
    for (std::size_t off = 0; off < img.size(); off += headlink::kBootChunkBytes) {
      headlink::BootWrite w;
      w.offset = static_cast<std::uint32_t>(off);
      w.data.assign(std::span(img).subspan(
          off, std::min<std::size_t>(headlink::kBootChunkBytes, img.size() - off)));
      deliver(w);
    }
    headlink::BootVerify v;
    v.image_size = static_cast<std::uint32_t>(img.size());
    v.crc32 = headlink::crc32(img);
    v.sha256 = headlink::Sha256::digest(img);
    deliver(v);
  }

  SimFlash flash_{kSlotBase, kSlotBytes};
  Updater updater_{flash_, {kSlot, kSectors, kRamBase, kRamBytes}};
  headlink::Hello hello_ = bootloader_hello();
  Recorder out_;
  Server server_{updater_, hello_, out_};
};

TEST_F(ServerTest, AnnouncesItselfAndAnswersHello) {
  server_.begin(0);
  ASSERT_EQ(out_.hellos.size(), 1u);
  EXPECT_EQ(out_.hellos[0].firmware_major, 4);
  deliver(headlink::Hello{});
  EXPECT_EQ(out_.hellos.size(), 2u);
}

TEST_F(ServerTest, StatusSaysBootloaderAndWhetherTheSlotIsValid) {
  server_.begin(0);
  server_.poll(0);
  ASSERT_EQ(out_.statuses.size(), 1u);
  EXPECT_EQ(out_.statuses[0].mode, headlink::NodeMode::bootloader);
  EXPECT_EQ(out_.statuses[0].health, headlink::Health::caution);  // empty slot
  server_.poll(headlink::kNodeStatusPeriodUs - 1);
  EXPECT_EQ(out_.statuses.size(), 1u);
  update(make_image(4096));
  ASSERT_EQ(out_.boot_acks.back().request, MessageId::boot_verify);
  ASSERT_EQ(out_.boot_acks.back().error, BootError::ok);
  server_.poll(headlink::kNodeStatusPeriodUs);
  ASSERT_EQ(out_.statuses.size(), 2u);
  EXPECT_EQ(out_.statuses[1].health, headlink::Health::nominal);
  EXPECT_EQ(out_.statuses[1].seq, 1);
}

TEST_F(ServerTest, BootEnterIsAcknowledgedOnlyWithTheMagic) {
  headlink::BootEnter m;
  m.tag = 7;
  deliver(m);
  m.magic = 1;
  deliver(m);
  ASSERT_EQ(out_.boot_acks.size(), 2u);
  EXPECT_EQ(out_.boot_acks[0].tag, 7);
  EXPECT_EQ(out_.boot_acks[0].error, BootError::ok);
  EXPECT_EQ(out_.boot_acks[1].error, BootError::bad_magic);
}

TEST_F(ServerTest, UndecodableBootMessageGetsADecodeErrorAck) {
  const std::uint8_t short_payload[] = {1};
  server_.handle(static_cast<std::uint8_t>(MessageId::boot_write), short_payload, 0);
  ASSERT_EQ(out_.acks.size(), 1u);
  EXPECT_EQ(out_.acks[0].request, MessageId::boot_write);
  EXPECT_EQ(out_.acks[0].code, headlink::AckCode::decode_error);
  EXPECT_TRUE(out_.boot_acks.empty());
}

TEST_F(ServerTest, ApplicationCommandsAreIgnored) {
  headlink::MoveAxis m;
  deliver(m);
  EXPECT_TRUE(out_.acks.empty());
  EXPECT_TRUE(out_.boot_acks.empty());
  EXPECT_TRUE(out_.hellos.empty());
}

TEST_F(ServerTest, JumpResetsOnlyAfterAVerifiedImageAndTheAckDelay) {
  deliver(headlink::BootJump{}, 0);
  ASSERT_EQ(out_.boot_acks.size(), 1u);
  EXPECT_NE(out_.boot_acks[0].error, BootError::ok);
  EXPECT_FALSE(server_.reset_due(1'000'000));
  update(make_image(2048));
  deliver(headlink::BootJump{}, 1000);
  EXPECT_EQ(out_.boot_acks.back().error, BootError::ok);
  EXPECT_FALSE(server_.reset_due(1000 + Server::kJumpDelayUs - 1));
  EXPECT_TRUE(server_.reset_due(1000 + Server::kJumpDelayUs));
}

}  // namespace
