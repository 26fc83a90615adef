// The emulated bootloader (hil/emulator/bootloader.hpp): the board's update logic over the
// emulated application slot. A fresh emulator starts its application; BootEnter reboots into the
// bootloader; a complete, verified update starts the application again with the new image's
// version; anything less (a power loss mid-update, an image for another board) leaves the node in
// its bootloader, still answering; the parameter sector is untouched by an update.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <type_traits>
#include <vector>

#include "headlink/crc.hpp"
#include "headlink/image.hpp"
#include "headlink/messages.hpp"
#include "headlink/sha256.hpp"
#include "hil_rig.hpp"
#include "test_image.hpp"

namespace vergence::emulator::test {
namespace {

namespace image = headlink::image;
using headlink::BootError;
using headlink::MessageId;

struct Received {
  std::vector<headlink::Hello> hellos;
  std::vector<headlink::BootAck> boot_acks;
  std::vector<headlink::NodeStatus> statuses;
  std::vector<headlink::Ack> acks;
};

void run(HilRig& rig, double seconds, Received& rx) {
  rig.send_heartbeats = false;
  const auto ticks = static_cast<std::uint64_t>(seconds * 1e4);
  for (std::uint64_t k = 0; k < ticks; ++k) {
    rig.emu->step();
    while (auto m = rig.emu->link().host_receive()) {
      headlink::dispatch(m->message_id, m->payload, [&](const auto& msg) {
        using T = std::decay_t<decltype(msg)>;
        if constexpr (std::is_same_v<T, headlink::Hello>) rx.hellos.push_back(msg);
        if constexpr (std::is_same_v<T, headlink::BootAck>) rx.boot_acks.push_back(msg);
        if constexpr (std::is_same_v<T, headlink::NodeStatus>) rx.statuses.push_back(msg);
        if constexpr (std::is_same_v<T, headlink::Ack>) rx.acks.push_back(msg);
      });
    }
  }
}

// Sends one boot step and returns its BootAck (the node answers within a few ticks).
template <class M>
headlink::BootAck step(HilRig& rig, M m) {
  static std::uint16_t tag = 100;
  m.tag = ++tag;
  host_send(rig, m);
  Received rx;
  run(rig, 0.002, rx);
  EXPECT_EQ(rx.boot_acks.size(), 1u) << M::kInfo.name;
  if (rx.boot_acks.empty()) return {};
  EXPECT_EQ(rx.boot_acks[0].tag, m.tag);
  return rx.boot_acks[0];
}

std::vector<std::uint8_t> test_image(
    image::Version v, std::size_t payload = 6000,
    image::BoardId board = image::BoardId::stm32f405_head_controller) {
  return boot::test::make_image(v, payload, static_cast<std::uint32_t>(board));
}

// Erase and write `img` (all of it, or the first `bytes`).
void write_image(HilRig& rig, const std::vector<std::uint8_t>& img, std::size_t bytes = SIZE_MAX) {
  headlink::BootErase e;
  e.image_size = static_cast<std::uint32_t>(img.size());
  ASSERT_EQ(step(rig, e).error, BootError::ok);
  for (std::size_t off = 0; off < std::min(bytes, img.size()); off += headlink::kBootChunkBytes) {
    headlink::BootWrite w;
    w.offset = static_cast<std::uint32_t>(off);
    w.data.assign(std::span(img).subspan(
        off, std::min<std::size_t>(headlink::kBootChunkBytes, img.size() - off)));
    const auto a = step(rig, w);
    ASSERT_EQ(a.error, BootError::ok) << "offset " << off;
    ASSERT_EQ(a.detail, off + w.data.view().size());
  }
}

headlink::BootVerify verify_of(const std::vector<std::uint8_t>& img) {
  headlink::BootVerify v;
  v.image_size = static_cast<std::uint32_t>(img.size());
  v.crc32 = headlink::crc32(img);
  v.sha256 = headlink::Sha256::digest(img);
  return v;
}

void enter_bootloader(HilRig& rig) {
  EXPECT_EQ(step(rig, headlink::BootEnter{}).error, BootError::ok);
  Received rx;
  run(rig, 0.05, rx);
  ASSERT_TRUE(rig.emu->in_bootloader());
  ASSERT_EQ(rx.hellos.size(), 1u);
  EXPECT_EQ(rx.hellos[0].board_id, 1u);  // answers for the head controller's slot
  EXPECT_NE(rx.hellos[0].capabilities & headlink::capability::kBootloader, 0u);
}

TEST(EmulatedBootloader, AFreshEmulatorStartsItsApplicationAtTheProjectVersion) {
  HilRig rig;
  Received rx;
  run(rig, 0.01, rx);
  EXPECT_FALSE(rig.emu->in_bootloader());
  ASSERT_EQ(rx.hellos.size(), 1u);
  EXPECT_EQ(rx.hellos[0].firmware_major, VERGENCE_VERSION_MAJOR);
  EXPECT_EQ(rx.hellos[0].firmware_minor, VERGENCE_VERSION_MINOR);
  EXPECT_NE(rx.hellos[0].capabilities & headlink::capability::kBootloader, 0u);
  EXPECT_EQ(std::string(rig.emu->running_image().name.data()), "vergence-hil");
}

TEST(EmulatedBootloader, TheApplicationRefusesBootStepsButEntersTheBootloaderOnRequest) {
  HilRig rig;
  EXPECT_EQ(step(rig, headlink::BootErase{0, 4096}).error, BootError::not_in_bootloader);
  headlink::BootEnter wrong;
  wrong.magic = 0x12345678;
  EXPECT_EQ(step(rig, wrong).error, BootError::bad_magic);
  EXPECT_FALSE(rig.emu->in_bootloader());
  enter_bootloader(rig);
  // In the bootloader the status says so, and motion commands do nothing.
  Received rx;
  host_send(rig, headlink::EnableAxes{7, 0x3F, true});
  run(rig, headlink::kNodeStatusPeriodUs * 1.5e-6, rx);
  ASSERT_FALSE(rx.statuses.empty());
  EXPECT_EQ(rx.statuses.back().mode, headlink::NodeMode::bootloader);
  EXPECT_EQ(rx.statuses.back().health, headlink::Health::nominal);  // the old image is valid
  EXPECT_TRUE(rx.acks.empty());
  for (std::size_t i = 0; i < rig.plant().axis_count(); ++i)
    EXPECT_EQ(rig.plant().axis(i).terminal_voltage_v(), 0.0) << i;
}

TEST(EmulatedBootloader, AVerifiedUpdateStartsTheNewVersionAndKeepsTheParameters) {
  HilRig rig;
  Received rx;
  run(rig, 0.01, rx);
  ASSERT_EQ(rx.hellos.size(), 1u);
  const std::uint32_t boot_counter = rx.hellos[0].boot_counter;
  enter_bootloader(rig);
  const auto img = test_image({2, 3, 4});
  write_image(rig, img);
  const auto v = step(rig, verify_of(img));
  ASSERT_EQ(v.error, BootError::ok);
  EXPECT_EQ(v.detail, headlink::crc32(img));
  EXPECT_EQ(step(rig, headlink::BootJump{}).error, BootError::ok);
  Received after;
  run(rig, 0.05, after);
  EXPECT_FALSE(rig.emu->in_bootloader());
  ASSERT_EQ(after.hellos.size(), 1u);
  EXPECT_EQ(after.hellos[0].firmware_major, 2);
  EXPECT_EQ(after.hellos[0].firmware_minor, 3);
  EXPECT_EQ(after.hellos[0].firmware_patch, 4);
  EXPECT_EQ(after.hellos[0].board_id, 2u);  // the application reports the emulator again
  // The parameter sector was not touched: the boot counter went on counting.
  EXPECT_EQ(after.hellos[0].boot_counter, boot_counter + 1);
}

TEST(EmulatedBootloader, APowerLossMidUpdateLeavesTheNodeInItsBootloaderAndAnUpdateRecovers) {
  HilRig rig;
  enter_bootloader(rig);
  const auto img = test_image({3, 0, 0});
  write_image(rig, img, img.size() / 2);
  rig.emu->power_cycle();
  Received rx;
  run(rig, headlink::kNodeStatusPeriodUs * 1.5e-6, rx);
  ASSERT_TRUE(rig.emu->in_bootloader());  // no valid image any more
  ASSERT_FALSE(rx.statuses.empty());
  EXPECT_EQ(rx.statuses.back().health, headlink::Health::caution);
  // The interrupted session is gone: writing on needs a new erase.
  headlink::BootWrite w;
  w.offset = static_cast<std::uint32_t>(img.size() / 2);
  w.data.assign(std::span(img).subspan(0, 128));
  EXPECT_EQ(step(rig, w).error, BootError::bad_offset);
  write_image(rig, img);
  ASSERT_EQ(step(rig, verify_of(img)).error, BootError::ok);
  ASSERT_EQ(step(rig, headlink::BootJump{}).error, BootError::ok);
  run(rig, 0.05, rx);
  EXPECT_FALSE(rig.emu->in_bootloader());
  EXPECT_EQ(rig.emu->running_image().version.major, 3);
}

TEST(EmulatedBootloader, RefusesImagesForAnotherBoardOrTooLargeOrCorrupt) {
  HilRig rig;
  enter_bootloader(rig);
  EXPECT_EQ(step(rig, headlink::BootErase{0, 300u * 1024u}).error, BootError::image_too_large);
  auto other = test_image({1, 0, 0}, 2048, static_cast<image::BoardId>(7));
  write_image(rig, other);
  const auto a = step(rig, verify_of(other));
  EXPECT_EQ(a.error, BootError::bad_image);
  EXPECT_EQ(a.detail, static_cast<std::uint32_t>(image::Check::wrong_board));
  auto img = test_image({1, 0, 0}, 2048);
  write_image(rig, img);
  auto bad = verify_of(img);
  bad.crc32 ^= 1u;
  EXPECT_EQ(step(rig, bad).error, BootError::crc_mismatch);
  EXPECT_NE(step(rig, headlink::BootJump{}).error, BootError::ok);
  Received rx;
  run(rig, 0.05, rx);
  EXPECT_TRUE(rig.emu->in_bootloader());
}

TEST(EmulatedBootloader, ABlankSlotStartsInTheBootloaderAndTheSlotFileKeepsAnUpdate) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("vergence-bootloader-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  EmulatorOptions options;
  options.blank_slot = true;
  options.app_slot_file = dir / "slot.bin";
  {
    HilRig rig(robot_at_zero(), options);
    Received rx;
    run(rig, 0.01, rx);
    ASSERT_TRUE(rig.emu->in_bootloader());
    const auto img = test_image({5, 6, 7});
    write_image(rig, img);
    ASSERT_EQ(step(rig, verify_of(img)).error, BootError::ok);
  }
  {
    HilRig rig(robot_at_zero(), options);  // a new run: the slot comes from the file
    Received rx;
    run(rig, 0.01, rx);
    EXPECT_FALSE(rig.emu->in_bootloader());
    ASSERT_EQ(rx.hellos.size(), 1u);
    EXPECT_EQ(rx.hellos[0].firmware_major, 5);
  }
  std::filesystem::remove_all(dir);
}

// A kept slot that an update erased (the emulator stopped before the new image's header) is not
// a new slot: the next run waits in its bootloader instead of programming its factory image over
// it, as the board would. Only a slot file that does not exist yet gets the factory image.
TEST(EmulatedBootloader, AKeptSlotLeftErasedByAnUpdateStartsInTheBootloader) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("vergence-bootloader-erased-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  EmulatorOptions options;
  options.app_slot_file = dir / "slot.bin";
  {
    HilRig rig(robot_at_zero(), options);  // no file yet: the factory image
    Received rx;
    run(rig, 0.01, rx);
    ASSERT_FALSE(rig.emu->in_bootloader());
    enter_bootloader(rig);
    headlink::BootErase e;
    e.image_size = 4096;
    ASSERT_EQ(step(rig, e).error, BootError::ok);
  }
  ASSERT_EQ(std::filesystem::file_size(options.app_slot_file), 192u * 1024u);
  {
    HilRig rig(robot_at_zero(), options);
    Received rx;
    run(rig, 0.01, rx);
    EXPECT_TRUE(rig.emu->in_bootloader());
    ASSERT_EQ(rx.hellos.size(), 1u);
    EXPECT_NE(rx.hellos[0].capabilities & headlink::capability::kBootloader, 0u);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vergence::emulator::test
