// The host's updater (host/link/updater.hpp) against the emulated head controller: the
// firmware core and the board's bootloader logic behind headlink's stream framing, run in real
// time on its own thread, as `vergence head flash` meets a node.
#include "vergence/link/updater.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "emulated_node.hpp"
#include "headlink/image.hpp"
#include "test_image.hpp"
#include "vergence/emulator/emulator.hpp"
#include "vergence/plant/config.hpp"
#include "vergence/transport/channel.hpp"
#include "vergence/transport/inprocess.hpp"

namespace {

namespace image = headlink::image;
namespace link = vergence::link;
namespace transport = vergence::transport;
namespace emulator = vergence::emulator;
using namespace std::chrono_literals;

std::vector<std::uint8_t> test_image(image::Version v, std::size_t payload = 20000,
                                     std::uint32_t board = 1) {
  return vergence::boot::test::make_image(v, payload, board);
}

// The default robot's emulated head controller.
class Node : public vergence::test::EmulatedNode {
 public:
  explicit Node(emulator::EmulatorOptions options = {})
      : EmulatedNode(vergence::plant::default_robot_config_path(VERGENCE_SOURCE_DIR),
                     std::move(options)) {}
};

struct Host {
  explicit Host(Node& node, transport::Duration command_timeout = 300ms)
      : channel(transport::make_stream_channel(node.host_end())), client(*channel, [&] {
          link::ClientOptions o;
          o.command_timeout = command_timeout;
          return o;
        }()) {
    client.connect();
  }
  std::unique_ptr<transport::MessageChannel> channel;
  link::Client client;
};

bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds timeout = 3s) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return done();
}

TEST(FirmwareImageFile, BadFilesAreRefusedWithTheReason) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("vergence-updater-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto write = [&](const char* name, const std::vector<std::uint8_t>& bytes) {
    std::ofstream(dir / name, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    return dir / name;
  };
  auto message = [](const std::filesystem::path& p) -> std::string {
    try {
      link::load_firmware_image(p);
    } catch (const link::UpdateError& e) {
      // Every update failure is a ClientError too: one catch sees every link failure.
      const link::ClientError& as_client = e;
      EXPECT_EQ(as_client.kind(), link::ClientError::Kind::update);
      return e.what();
    }
    return "accepted";
  };
  const auto good = test_image({1, 2, 3});
  EXPECT_EQ(link::load_firmware_image(write("good.bin", good)).header.version,
            (image::Version{1, 2, 3}));
  EXPECT_NE(message(dir / "missing.bin").find("no such image file"), std::string::npos);
  EXPECT_NE(message(write("short.bin", {1, 2, 3})).find("shorter than"), std::string::npos);
  auto truncated = good;
  truncated.resize(good.size() - 100);
  EXPECT_NE(message(write("truncated.bin", truncated)).find("payload bytes"), std::string::npos);
  auto corrupt = good;
  corrupt[image::kHeaderAreaBytes + 77] ^= 0x10;
  EXPECT_NE(message(write("corrupt.bin", corrupt)).find("CRC-32"), std::string::npos);
  auto text = std::vector<std::uint8_t>(4096, 'x');
  EXPECT_NE(message(write("text.bin", text)).find("bad magic"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Updater, WritesVerifiesRebootsIntoTheNewVersionAndRestoresParameters) {
  Node node;
  Host host(node);
  // A parameter set in RAM only: the reboot loses it, the updater puts it back (and saves it).
  const auto before = host.client.param_get(0x0001);  // heartbeat_timeout_s
  float timeout_s = 0;
  std::memcpy(&timeout_s, &before.raw, 4);
  const float changed = timeout_s + 0.25f;
  std::uint32_t raw = 0;
  std::memcpy(&raw, &changed, 4);
  host.client.param_set(0x0001, headlink::ParamType::float32, raw);

  const auto img = link::check_firmware_image(test_image({2, 3, 4}), "test image");
  std::vector<link::UpdateProgress> progress;
  link::UpdateOptions options;
  options.progress = [&](const link::UpdateProgress& p) { progress.push_back(p); };
  const link::UpdateResult r = link::update_firmware(host.client, img, options);

  EXPECT_EQ(r.before, (image::Version{VERGENCE_VERSION_MAJOR, VERGENCE_VERSION_MINOR,
                                      VERGENCE_VERSION_PATCH}));
  EXPECT_EQ(r.after, (image::Version{2, 3, 4}));
  EXPECT_EQ(r.bytes_sent, img.bytes.size());
  EXPECT_EQ(r.resumed_at, 0u);
  EXPECT_FALSE(r.was_in_bootloader);
  EXPECT_GT(r.params_checked, 100u);  // node and axis parameters
  EXPECT_EQ(r.params_restored, 1u);
  EXPECT_EQ(host.client.param_get(0x0001).raw, raw);
  EXPECT_EQ(node.running_major(), 2);
  EXPECT_FALSE(node.in_bootloader());
  EXPECT_GE(host.client.node_resets(), 2u);  // into the bootloader and out again
  // Progress: every phase in order, writing up to the whole image.
  ASSERT_FALSE(progress.empty());
  std::size_t last_done = 0;
  bool saw_full_write = false;
  for (const auto& p : progress) {
    if (p.phase != link::UpdateProgress::Phase::writing) continue;
    EXPECT_GT(p.bytes_done, last_done);
    last_done = p.bytes_done;
    saw_full_write = saw_full_write || p.bytes_done == img.bytes.size();
  }
  EXPECT_TRUE(saw_full_write);
  EXPECT_EQ(progress.back().phase, link::UpdateProgress::Phase::parameters);
}

TEST(Updater, AnInterruptedUpdateResumesWhereTheBootloaderStopped) {
  Node node;
  Host host(node);
  const auto img = link::check_firmware_image(test_image({3, 1, 0}), "test image");
  link::UpdateOptions stop_half_way;
  std::size_t written = 0;
  stop_half_way.progress = [&](const link::UpdateProgress& p) {
    if (p.phase == link::UpdateProgress::Phase::writing) written = p.bytes_done;
  };
  stop_half_way.cancelled = [&] { return written >= img.bytes.size() / 2; };
  try {
    link::update_firmware(host.client, img, stop_half_way);
    FAIL() << "the update was not interrupted";
  } catch (const link::UpdateError& e) {
    EXPECT_NE(std::string(e.what()).find("run the same `vergence head flash` again"),
              std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(node.in_bootloader());

  const link::UpdateResult r = link::update_firmware(host.client, img);
  EXPECT_TRUE(r.was_in_bootloader);
  // The writes still in flight when it stopped landed too: it resumes at or after the last
  // acknowledged byte, within one window of chunks.
  EXPECT_GE(r.resumed_at, written);
  EXPECT_LE(r.resumed_at, written + link::UpdateOptions{}.window * headlink::kBootChunkBytes);
  EXPECT_EQ(r.bytes_sent, img.bytes.size() - r.resumed_at);
  EXPECT_EQ(r.after, (image::Version{3, 1, 0}));
  EXPECT_EQ(r.params_checked, 0u);  // no application ran to read them from
  EXPECT_EQ(node.running_major(), 3);
}

TEST(Updater, ResumingWithAnotherImageStartsOver) {
  Node node;
  Host host(node);
  const auto first = link::check_firmware_image(test_image({4, 0, 0}), "first");
  link::UpdateOptions stop;
  std::size_t written = 0;
  stop.progress = [&](const link::UpdateProgress& p) { written = p.bytes_done; };
  stop.cancelled = [&] { return written >= 8192; };
  EXPECT_THROW(link::update_firmware(host.client, first, stop), link::UpdateError);
  // An interrupted update is one of the link library's errors, of its own kind.
  try {
    written = 0;
    link::update_firmware(host.client, first, stop);
    ADD_FAILURE() << "not interrupted";
  } catch (const link::ClientError& e) {
    EXPECT_EQ(e.kind(), link::ClientError::Kind::interrupted) << e.what();
    EXPECT_NE(dynamic_cast<const link::UpdateInterrupted*>(&e), nullptr) << e.what();
  }
  const auto second = link::check_firmware_image(test_image({5, 0, 0}), "second");
  const link::UpdateResult r = link::update_firmware(host.client, second);
  EXPECT_EQ(r.after, (image::Version{5, 0, 0}));
  EXPECT_GT(r.bytes_sent, second.bytes.size());  // the resumed part, then all of it again
  EXPECT_EQ(node.running_major(), 5);
}

// What the bootloader would refuse after its erase is refused in the file check, before
// anything is sent (the one check both run: headlink::image::check_image).
TEST(FirmwareImageFile, WhatTheBootloaderWouldRefuseIsRefusedBeforeAnythingIsSent) {
  using vergence::boot::test::kSlot;
  const auto refusal = [](std::vector<std::uint8_t> bytes) -> std::string {
    try {
      link::check_firmware_image(std::move(bytes), "x.bin");
    } catch (const link::UpdateError& e) {
      return e.what();
    }
    return "accepted";
  };
  // Re-stamps an image after its payload was changed (the file is consistent in itself).
  const auto restamp = [](std::vector<std::uint8_t> img, image::Slot slot = kSlot) {
    EXPECT_EQ(image::stamp(img, slot, {1, 0, 0}, "head-controller"), image::Check::ok);
    return img;
  };
  const auto set_word = [](std::vector<std::uint8_t> img, std::size_t word, std::uint32_t v) {
    vergence::boot::test::put_u32(img, image::kHeaderAreaBytes + 4 * word, v);
    return img;
  };
  const auto good = test_image({1, 0, 0}, 4096);
  EXPECT_EQ(refusal(good), "accepted");

  const image::Slot elsewhere{kSlot.board, 0x0800'8000u, kSlot.capacity};
  const std::string at = refusal(vergence::boot::test::make_image(4096, 1, elsewhere));
  EXPECT_NE(at.find("linked for flash address 0x08008000"), std::string::npos) << at;
  EXPECT_NE(at.find("slot is at 0x08010000"), std::string::npos) << at;

  const std::string board = refusal(test_image({1, 0, 0}, 4096, 9));
  EXPECT_NE(board.find("built for board 9, which this vergence does not know"), std::string::npos)
      << board;

  for (const std::uint32_t sp : {0x1000'1000u, 0x2002'0008u, 0x2000'1004u, 0x0u}) {
    const std::string r = refusal(restamp(set_word(good, 0, sp)));
    EXPECT_NE(r.find("vector table cannot start"), std::string::npos) << std::hex << sp << r;
  }
  EXPECT_EQ(refusal(restamp(set_word(good, 0, 0x2002'0000u))), "accepted");  // top of RAM
  const std::uint32_t code = kSlot.address + image::kHeaderAreaBytes;
  for (const std::uint32_t pc : {code + 0x200u,       // even: not Thumb
                                 kSlot.address + 1u,  // in the header area
                                 code + 4096u + 1u,   // past the image's end
                                 0x0800'0101u}) {     // in the bootloader
    const std::string r = refusal(restamp(set_word(good, 1, pc)));
    EXPECT_NE(r.find("reset vector"), std::string::npos) << std::hex << pc << r;
  }
  EXPECT_EQ(refusal(restamp(set_word(good, 1, code + 4095u))), "accepted");  // its last byte

  // Larger than the slot: stamped for a bigger slot at the same address.
  const image::Slot big{kSlot.board, kSlot.address, 1024u * 1024u};
  const std::string size = refusal(vergence::boot::test::make_image(kSlot.capacity, 1, big));
  EXPECT_NE(size.find("larger than the 196096 bytes the application slot holds"), std::string::npos)
      << size;
}

// The node refuses before its erase (an image built for another board than the bootloader's,
// one too large for its slot): the updater sends it back to its application, which answers.
// The images are handed to the updater without the file check, as if host and node disagreed.
TEST(Updater, ARefusalBeforeTheEraseReturnsTheNodeToItsApplication) {
  Node node;
  Host host(node);
  const auto unchecked = [](std::vector<std::uint8_t> bytes) {
    link::FirmwareImage img;
    img.header = image::decode(bytes).header;
    img.bytes = std::move(bytes);
    return img;
  };
  const image::Slot big{image::BoardId::stm32f405_head_controller, 0x0801'0000u, 1024u * 1024u};
  const auto oversize = unchecked(vergence::boot::test::make_image(192u * 1024u, 3, big));
  const auto other_board = unchecked(test_image({6, 0, 0}, 4096, 9));
  for (const auto* img : {&oversize, &other_board}) {
    try {
      link::update_firmware(host.client, *img);
      FAIL() << "accepted";
    } catch (const link::UpdateError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("nothing was erased: the head controller runs its application " +
                          link::version_string({VERGENCE_VERSION_MAJOR, VERGENCE_VERSION_MINOR,
                                                VERGENCE_VERSION_PATCH}) +
                          " again"),
                std::string::npos)
          << what;
    }
    // The application answers Hello (not the bootloader), and the old image still runs.
    EXPECT_FALSE(node.in_bootloader());
    const headlink::Hello h = host.client.request_hello(1s);
    EXPECT_EQ(h.firmware_major, VERGENCE_VERSION_MAJOR);
    EXPECT_EQ(node.running_major(), VERGENCE_VERSION_MAJOR);
    headlink::BootWrite probe;
    probe.offset = 0xFFFF'FFFFu;
    EXPECT_EQ(host.client.boot_step(probe, 1s).error, headlink::BootError::not_in_bootloader);
  }
}

TEST(Updater, APowerLossMidUpdateLeavesABootloaderThatTakesTheUpdateAgain) {
  Node node;
  Host host(node);
  const auto img = link::check_firmware_image(test_image({7, 0, 0}), "test image");
  link::UpdateOptions options;
  bool cut = false;
  options.progress = [&](const link::UpdateProgress& p) {
    if (!cut && p.phase == link::UpdateProgress::Phase::writing && p.bytes_done > 10000) {
      node.cut_power();
      cut = true;
    }
  };
  EXPECT_THROW(link::update_firmware(host.client, img, options), std::runtime_error);
  // The old image's header sector was erased first: the node stays in its bootloader.
  ASSERT_TRUE(wait_until([&] { return node.in_bootloader(); }));
  const link::UpdateResult r = link::update_firmware(host.client, img);
  EXPECT_TRUE(r.was_in_bootloader);
  EXPECT_EQ(r.resumed_at, 0u);  // the bootloader's session did not survive the power loss
  EXPECT_EQ(r.after, (image::Version{7, 0, 0}));
}

// The update's first question (is the node in its bootloader?) is asked again when its answer
// is lost: every answer from 0.4 s to 0.8 s of the node's time is dropped, and the update
// starts at 0.5 s.
TEST(Updater, AsksItsFirstQuestionAgainWhenTheAnswerIsLost) {
  emulator::EmulatorOptions options;
  options.faults.push_back(emulator::parse_fault_flag(
      "frame_loss,probability=1,direction=node_to_host,start_s=0.4,duration_s=0.4"));
  const auto started = std::chrono::steady_clock::now();
  Node node(options);
  Host host(node, 60ms);
  const auto img = link::check_firmware_image(test_image({8, 0, 0}, 4000), "test image");
  link::UpdateOptions update;
  update.keep_params = false;
  update.retries = 20;  // 20 × 60 ms outlasts the 0.4 s without answers
  std::this_thread::sleep_until(started + 500ms);
  const link::UpdateResult r = link::update_firmware(host.client, img, update);
  EXPECT_EQ(r.after, (image::Version{8, 0, 0}));
  EXPECT_EQ(node.running_major(), 8);
}

TEST(Updater, SurvivesALossyLink) {
  emulator::EmulatorOptions options;
  options.faults.push_back(emulator::parse_fault_flag("frame_loss,probability=0.03"));
  Node node(options);
  Host host(node, 60ms);
  const auto img = link::check_firmware_image(test_image({8, 0, 0}, 8000), "test image");
  link::UpdateOptions update;
  update.keep_params = false;
  update.retries = 20;
  const link::UpdateResult r = link::update_firmware(host.client, img, update);
  EXPECT_EQ(r.after, (image::Version{8, 0, 0}));
  EXPECT_EQ(node.running_major(), 8);
}

}  // namespace
