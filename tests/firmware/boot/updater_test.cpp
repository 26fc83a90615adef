#include "vergence/boot/updater.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "headlink/crc.hpp"
#include "headlink/sha256.hpp"
#include "sim_flash.hpp"
#include "test_image.hpp"

namespace {

using headlink::BootError;
using vergence::boot::SectorSpan;
using vergence::boot::Updater;
using vergence::boot::UpdaterConfig;
using vergence::boot::test::kRamBase;
using vergence::boot::test::kRamBytes;
using vergence::boot::test::kSlot;
using vergence::boot::test::kSlotBase;
using vergence::boot::test::kSlotBytes;
using vergence::boot::test::make_image;
using vergence::boot::test::SimFlash;
namespace image = headlink::image;

constexpr SectorSpan kSectors[] = {{0x0801'0000u, 64u * 1024u}, {0x0802'0000u, 128u * 1024u}};

UpdaterConfig config() {
  return {kSlot, kSectors, kRamBase, kRamBytes};
}

// The host's side of an update, as `vergence head flash` performs it.
struct Host {
  Updater& updater;
  std::uint16_t tag = 0;

  headlink::BootAck erase(std::uint32_t bytes) {
    headlink::BootErase m;
    m.tag = ++tag;
    m.image_size = bytes;
    return updater.erase(m);
  }
  headlink::BootAck write(std::span<const std::uint8_t> img, std::uint32_t offset,
                          std::size_t bytes) {
    headlink::BootWrite m;
    m.tag = ++tag;
    m.offset = offset;
    m.data.assign(img.subspan(offset, bytes));
    return updater.write(m);
  }
  headlink::BootAck verify(std::span<const std::uint8_t> img) {
    headlink::BootVerify m;
    m.tag = ++tag;
    m.image_size = static_cast<std::uint32_t>(img.size());
    m.crc32 = headlink::crc32(img);
    m.sha256 = headlink::Sha256::digest(img);
    return updater.verify(m);
  }
  // The whole sequence; returns the first failing ack, or the verify ack.
  headlink::BootAck flash(std::span<const std::uint8_t> img) {
    auto a = erase(static_cast<std::uint32_t>(img.size()));
    if (a.error != BootError::ok) return a;
    for (std::uint32_t off = 0; off < img.size(); off += headlink::kBootChunkBytes) {
      const std::size_t n = std::min<std::size_t>(headlink::kBootChunkBytes, img.size() - off);
      a = write(img, off, n);
      if (a.error != BootError::ok) return a;
      EXPECT_EQ(a.detail, off + n);
    }
    return verify(img);
  }
};

TEST(Updater, ErasedFlashHasNoValidApplication) {
  SimFlash flash(kSlotBase, kSlotBytes);
  const Updater u(flash, config());
  EXPECT_FALSE(u.check_slot().valid());
  EXPECT_EQ(u.check_slot().check, image::Check::bad_magic);
}

TEST(Updater, CompleteUpdateMakesTheSlotValidAndJumpable) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  const auto img = make_image(20'000);
  const auto ack = host.flash(img);
  ASSERT_EQ(ack.error, BootError::ok);
  EXPECT_EQ(ack.request, headlink::MessageId::boot_verify);
  EXPECT_EQ(ack.detail, headlink::crc32(img));
  const auto slot = u.check_slot();
  ASSERT_TRUE(slot.valid()) << image::to_string(slot.check);
  EXPECT_EQ(slot.initial_sp, kRamBase + 0x1'0000u);
  EXPECT_EQ(slot.reset_vector & 1u, 1u);
  // The slot holds exactly the image file.
  EXPECT_TRUE(std::equal(img.begin(), img.end(), flash.bytes().begin()));
  headlink::BootJump j;
  j.tag = 77;
  const auto jump = u.jump(j);
  EXPECT_EQ(jump.error, BootError::ok);
  EXPECT_EQ(jump.tag, 77);
  // Only the sector the image needs was erased, header sector first.
  ASSERT_EQ(flash.erased_sectors.size(), 1u);
  EXPECT_EQ(flash.erased_sectors[0], 0x0801'0000u);
}

TEST(Updater, LargeImageErasesBothSectorsInAddressOrder) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  const auto img = make_image(100'000, 3);
  ASSERT_EQ(host.flash(img).error, BootError::ok);
  EXPECT_EQ(flash.erased_sectors, (std::vector<std::uint32_t>{0x0801'0000u, 0x0802'0000u}));
  EXPECT_TRUE(u.check_slot().valid());
}

TEST(Updater, ShortLastChunkIsPaddedAndVerified) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  auto img = make_image(1000);  // 1512 bytes: the last 128-byte chunk is 104 long
  ASSERT_EQ(img.size() % headlink::kBootChunkBytes, 104u);
  EXPECT_EQ(host.flash(img).error, BootError::ok);
  EXPECT_TRUE(u.check_slot().valid());
}

// The power can fail after any flash operation of an update over a valid application. Every
// time, the slot must not be valid (unless the cut came after the header was complete), and a
// fresh update after the restart must succeed.
TEST(Updater, PowerLossAnywhereLeavesTheBootloaderInChargeAndRecoverable) {
  const auto old_img = make_image(30'000, 5);
  const auto new_img = make_image(40'000, 6);
  SimFlash probe(kSlotBase, kSlotBytes);
  {
    Updater u(probe, config());
    Host host{u};
    ASSERT_EQ(host.flash(old_img).error, BootError::ok);
  }
  const int before = probe.operations();
  {
    Updater u(probe, config());
    Host host{u};
    ASSERT_EQ(host.flash(new_img).error, BootError::ok);
  }
  const int update_ops = probe.operations() - before;
  ASSERT_GT(update_ops, 300);

  for (int cut = 0; cut <= update_ops; cut += (cut < 4 || cut > update_ops - 4) ? 1 : 37) {
    SimFlash flash(kSlotBase, kSlotBytes);
    {
      Updater u(flash, config());
      Host host{u};
      ASSERT_EQ(host.flash(old_img).error, BootError::ok);
    }
    flash.cut_power_after(cut);
    {
      Updater u(flash, config());
      Host host{u};
      host.flash(new_img);  // dies somewhere
    }
    flash.restore_power();
    // Restart: a new bootloader instance looks at what is left.
    Updater after(flash, config());
    const auto slot = after.check_slot();
    if (cut >= update_ops) {
      EXPECT_TRUE(slot.valid()) << "cut " << cut << ": the update had completed";
    } else {
      EXPECT_FALSE(slot.valid()) << "cut after " << cut << " of " << update_ops
                                 << " operations left a slot that would be jumped to";
    }
    Host host{after};
    ASSERT_EQ(host.flash(new_img).error, BootError::ok) << "cut " << cut;
    EXPECT_TRUE(after.check_slot().valid());
    EXPECT_TRUE(std::equal(new_img.begin(), new_img.end(), flash.bytes().begin()));
  }
}

TEST(Updater, WrongCrcOrShaInVerifyLeavesTheSlotInvalid) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  const auto img = make_image(4096);
  ASSERT_EQ(host.erase(static_cast<std::uint32_t>(img.size())).error, BootError::ok);
  for (std::uint32_t off = 0; off < img.size(); off += 128) {
    ASSERT_EQ(host.write(img, off, 128).error, BootError::ok);
  }
  headlink::BootVerify m;
  m.image_size = static_cast<std::uint32_t>(img.size());
  m.crc32 = headlink::crc32(img) ^ 1u;
  m.sha256 = headlink::Sha256::digest(img);
  auto a = u.verify(m);
  EXPECT_EQ(a.error, BootError::crc_mismatch);
  EXPECT_EQ(a.detail, headlink::crc32(img));  // the CRC the node computed, for the host's log
  EXPECT_FALSE(u.check_slot().valid());
  m.crc32 = headlink::crc32(img);
  m.sha256[5] ^= 0x10;
  EXPECT_EQ(u.verify(m).error, BootError::sha256_mismatch);
  EXPECT_FALSE(u.check_slot().valid());
  headlink::BootJump j;
  EXPECT_EQ(u.jump(j).error, BootError::not_verified);
  // The right digest still completes the same session.
  m.sha256 = headlink::Sha256::digest(img);
  EXPECT_EQ(u.verify(m).error, BootError::ok);
  EXPECT_TRUE(u.check_slot().valid());
}

TEST(Updater, ChunkCorruptedInTransitIsCaughtAtVerify) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  const auto img = make_image(4096);
  auto sent = img;
  sent[2000] ^= 0x04;  // the host's digest is of the good image
  ASSERT_EQ(host.erase(static_cast<std::uint32_t>(img.size())).error, BootError::ok);
  for (std::uint32_t off = 0; off < sent.size(); off += 128)
    host.write(sent, off, 128);
  EXPECT_EQ(host.verify(img).error, BootError::crc_mismatch);
  EXPECT_FALSE(u.check_slot().valid());
}

TEST(Updater, OversizeImageIsRefusedBeforeAnythingIsErased) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  ASSERT_EQ(host.flash(make_image(1024)).error, BootError::ok);
  const auto a = host.erase(kSlotBytes + 4);
  EXPECT_EQ(a.error, BootError::image_too_large);
  EXPECT_EQ(a.detail, kSlotBytes);
  EXPECT_EQ(flash.erased_sectors.size(), 1u);  // only the first update's erase
  EXPECT_TRUE(u.check_slot().valid());
  EXPECT_EQ(host.erase(100).error, BootError::image_too_large);  // smaller than a header
}

TEST(Updater, ImageForAnotherBoardIsRefusedAtVerify) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  const image::Slot other{static_cast<image::BoardId>(2), kSlotBase, kSlotBytes};
  const auto img = make_image(2048, 1, other);
  const auto a = host.flash(img);
  EXPECT_EQ(a.error, BootError::bad_image);
  EXPECT_EQ(a.detail, static_cast<std::uint32_t>(image::Check::wrong_board));
  EXPECT_FALSE(u.check_slot().valid());
  EXPECT_EQ(flash.bytes()[0], 0xFF) << "the header of a refused image must never be written";
}

TEST(Updater, ImageLinkedForAnotherAddressIsRefused) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  const image::Slot other{kSlot.board, 0x0800'8000u, kSlotBytes};
  const auto a = host.flash(make_image(2048, 1, other));
  EXPECT_EQ(a.error, BootError::bad_image);
  EXPECT_EQ(a.detail, static_cast<std::uint32_t>(image::Check::wrong_load_address));
}

TEST(Updater, ImageWhoseHeaderDisagreesWithItsPayloadIsRefused) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  auto img = make_image(2048);
  img[1000] ^= 0xFF;  // the host sends (and digests) a damaged file
  const auto a = host.flash(img);
  EXPECT_EQ(a.error, BootError::bad_image);
  EXPECT_EQ(a.detail, static_cast<std::uint32_t>(image::Check::bad_crc));
}

TEST(Updater, BadVectorTableIsRefused) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  auto img = make_image(2048);
  vergence::boot::test::put_u32(img, 512 + 4, 0x0800'0101u);  // reset vector in the bootloader
  image::stamp(img, kSlot, {1, 0, 0}, "bad");
  const auto a = host.flash(img);
  EXPECT_EQ(a.error, BootError::bad_image);
  EXPECT_EQ(a.detail, static_cast<std::uint32_t>(image::Check::bad_vector_table));
  EXPECT_FALSE(u.check_slot().valid());
  // Refused before the header was written: the slot has no header at all, not one that a later
  // check would have to catch.
  EXPECT_EQ(u.check_slot().check, image::Check::bad_magic);
}

TEST(Updater, WritesMustBeInOrderAndAfterAnErase) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  const auto img = make_image(4096);
  EXPECT_EQ(host.write(img, 0, 128).error, BootError::bad_offset);  // no erase yet
  ASSERT_EQ(host.erase(static_cast<std::uint32_t>(img.size())).error, BootError::ok);
  auto a = host.write(img, 128, 128);  // skipped the first chunk
  EXPECT_EQ(a.error, BootError::bad_offset);
  EXPECT_EQ(a.detail, 0u);
  EXPECT_EQ(host.write(img, 0, 128).error, BootError::ok);
  EXPECT_EQ(host.write(img, 0, 128).error, BootError::bad_offset);  // repeated
  EXPECT_EQ(host.write(img, 128, 6).error, BootError::bad_offset);  // unaligned, not last
  a = host.write(img, 128, 128);
  EXPECT_EQ(a.error, BootError::ok);
  EXPECT_EQ(a.detail, 256u);
  // Verify before everything was written.
  EXPECT_EQ(host.verify(img).error, BootError::not_verified);
  // Past the announced size.
  headlink::BootWrite w;
  w.offset = static_cast<std::uint32_t>(img.size()) - 4;
  w.data.assign(std::span(img).first(8));
  EXPECT_EQ(u.write(w).error, BootError::bad_offset);
}

TEST(Updater, FlashErrorIsReported) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  const auto img = make_image(4096);
  ASSERT_EQ(host.erase(static_cast<std::uint32_t>(img.size())).error, BootError::ok);
  for (std::uint32_t off = 0; off < 1024; off += 128)
    host.write(img, off, 128);
  flash.cut_power_after(0);
  EXPECT_EQ(host.write(img, 1024, 128).error, BootError::flash_error);
  flash.restore_power();
  // The session is over: writes need a new erase.
  EXPECT_EQ(host.write(img, 1152, 128).error, BootError::bad_offset);
}

TEST(Updater, RepeatedVerifyAfterSuccessIsIdempotent) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  const auto img = make_image(4096);
  ASSERT_EQ(host.flash(img).error, BootError::ok);
  EXPECT_EQ(host.verify(img).error, BootError::ok);  // the host lost the first ack
  EXPECT_TRUE(u.check_slot().valid());
}

TEST(Updater, CorruptionOfTheFlashAfterwardsIsCaughtBeforeTheJump) {
  SimFlash flash(kSlotBase, kSlotBytes);
  Updater u(flash, config());
  Host host{u};
  const auto img = make_image(4096);
  ASSERT_EQ(host.flash(img).error, BootError::ok);
  flash.bytes()[3000] ^= 0x01;  // a bit flips in the field
  EXPECT_EQ(u.check_slot().check, image::Check::bad_crc);
  headlink::BootJump j;
  EXPECT_EQ(u.jump(j).error, BootError::bad_image);
}

}  // namespace
