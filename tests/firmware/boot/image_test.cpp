#include "headlink/image.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "test_image.hpp"

namespace {

namespace image = headlink::image;
using vergence::boot::test::kSlot;
using vergence::boot::test::make_image;

TEST(Image, StampedImageChecksValid) {
  const auto img = make_image(4096);
  const auto d = image::check_image(img, kSlot);
  ASSERT_EQ(d.check, image::Check::ok) << image::to_string(d.check);
  EXPECT_EQ(d.header.image_size, 4096u);
  EXPECT_EQ(d.header.load_address, kSlot.address);
  EXPECT_EQ(d.header.version, (image::Version{1, 2, 3}));
  EXPECT_EQ(std::string(d.header.name.data()), "head-controller");
}

// The record's byte layout is a contract with the host updater and older bootloaders.
TEST(Image, RecordLayoutIsPinned) {
  const auto img = make_image(64);
  EXPECT_EQ(img[0], 'V');
  EXPECT_EQ(img[1], 'G');
  EXPECT_EQ(img[2], 'I');
  EXPECT_EQ(img[3], 'M');
  EXPECT_EQ(img[4] | (img[5] << 8), 1);     // header version
  EXPECT_EQ(img[6] | (img[7] << 8), 512);   // header bytes
  EXPECT_EQ(img[8], 1);                     // board id 1 = STM32F405 head controller
  EXPECT_EQ(img[12] | (img[13] << 8), 64);  // image size
  EXPECT_EQ(img[16] | (img[17] << 8) | (img[18] << 16) | (img[19] << 24), 0x0801'0000);
  EXPECT_EQ(img[20], 1);
  EXPECT_EQ(img[21], 2);
  EXPECT_EQ(img[22], 3);
  for (std::size_t i = image::kRecordBytes; i < image::kHeaderAreaBytes; ++i) {
    ASSERT_EQ(img[i], 0) << "padding byte " << i;
  }
  const std::uint32_t crc = headlink::crc32(std::span(img).subspan(512));
  EXPECT_EQ(static_cast<std::uint32_t>(img[24]) | (static_cast<std::uint32_t>(img[25]) << 8) |
                (static_cast<std::uint32_t>(img[26]) << 16) |
                (static_cast<std::uint32_t>(img[27]) << 24),
            crc);
}

TEST(Image, EncodeDecodeRoundTrip) {
  image::Header h;
  h.board_id = 1;
  h.image_size = 1234 * 4;
  h.load_address = 0x0801'0000;
  h.version = {9, 8, 7};
  h.payload_crc32 = 0xDEADBEEF;
  for (std::size_t i = 0; i < 32; ++i)
    h.payload_sha256[i] = static_cast<std::uint8_t>(i);
  h.name = {'x', 'y'};
  std::array<std::uint8_t, image::kRecordBytes> rec{};
  h.header_crc32 = image::encode(h, rec);
  const auto d = image::decode(rec);
  ASSERT_EQ(d.check, image::Check::ok);
  EXPECT_EQ(d.header.payload_crc32, h.payload_crc32);
  EXPECT_EQ(d.header.payload_sha256, h.payload_sha256);
  EXPECT_EQ(d.header.version, h.version);
  EXPECT_EQ(d.header.header_crc32, h.header_crc32);
}

TEST(Image, ErasedSlotHasNoMagic) {
  std::vector<std::uint8_t> erased(4096, 0xFF);
  EXPECT_EQ(image::check_image(erased, kSlot).check, image::Check::bad_magic);
}

TEST(Image, ShortInputIsTruncated) {
  const auto img = make_image(64);
  EXPECT_EQ(image::decode(std::span(img).first(40)).check, image::Check::truncated);
  EXPECT_EQ(image::check_image(std::span(img).first(img.size() - 4), kSlot).check,
            image::Check::truncated);
}

TEST(Image, EveryHeaderByteIsProtected) {
  const auto img = make_image(256);
  for (std::size_t i = 0; i < image::kRecordBytes; ++i) {
    auto bad = img;
    bad[i] ^= 0x01;
    EXPECT_NE(image::check_image(bad, kSlot).check, image::Check::ok) << "byte " << i;
  }
}

TEST(Image, HeaderVersionAndSizeAreChecked) {
  auto img = make_image(256);
  // A future header version, correctly CRC'd, is refused as such (not as a CRC error).
  auto h = image::decode(img).header;
  h.header_version = 2;
  image::encode(h, std::span(img).first<image::kRecordBytes>());
  EXPECT_EQ(image::decode(img).check, image::Check::bad_header_version);
  h.header_version = 1;
  h.header_bytes = 256;
  image::encode(h, std::span(img).first<image::kRecordBytes>());
  EXPECT_EQ(image::decode(img).check, image::Check::bad_header_size);
}

TEST(Image, PayloadCorruptionFailsCrc) {
  auto img = make_image(1024);
  img[600] ^= 0x80;
  EXPECT_EQ(image::check_image(img, kSlot).check, image::Check::bad_crc);
}

TEST(Image, ShaCatchesWhatCrcMisses) {
  // Keep the CRC right but change the payload: restamp the CRC only.
  auto img = make_image(1024);
  auto h = image::decode(img).header;
  img[700] ^= 0x01;
  h.payload_crc32 = headlink::crc32(std::span(img).subspan(512));
  image::encode(h, std::span(img).first<image::kRecordBytes>());
  EXPECT_EQ(image::check_image(img, kSlot).check, image::Check::bad_sha256);
}

TEST(Image, ImageForAnotherBoardOrSlotIsRefused) {
  const image::Slot other_board{static_cast<image::BoardId>(7), kSlot.address, kSlot.capacity};
  EXPECT_EQ(image::check_image(make_image(256, 1, other_board), kSlot).check,
            image::Check::wrong_board);
  const image::Slot other_address{kSlot.board, 0x0802'0000u, kSlot.capacity};
  EXPECT_EQ(image::check_image(make_image(256, 1, other_address), kSlot).check,
            image::Check::wrong_load_address);
}

// The full check (the one the host runs on a file and the bootloader before it writes a header
// or jumps) includes the vector table, against the board's target.
TEST(Image, TheFullCheckRefusesAVectorTableThatCannotStart) {
  const image::Target& target = image::kHeadControllerTarget;
  EXPECT_EQ(image::target_for(1), &image::kHeadControllerTarget);
  EXPECT_EQ(image::target_for(0), nullptr);
  EXPECT_EQ(image::target_for(7), nullptr);
  EXPECT_EQ(target.slot.address, kSlot.address);
  EXPECT_EQ(target.slot.capacity, kSlot.capacity);
  const auto good = make_image(1024);
  EXPECT_EQ(image::check_image(good, target).check, image::Check::ok);
  const std::uint32_t code = kSlot.address + image::kHeaderAreaBytes;
  struct Case {
    std::size_t word;
    std::uint32_t value;
    bool ok;
  };
  const Case cases[] = {
      {0, 0x2002'0000u, true},         // the top of RAM (the stack grows down from it)
      {0, 0x2000'0008u, true},         //
      {0, 0x2000'0000u, false},        // no room below it
      {0, 0x2002'0008u, false},        // above RAM
      {0, 0x2000'1004u, false},        // not 8-byte aligned
      {0, 0x1000'8000u, false},        // CCM, not the RAM the target names
      {1, code + 1u, true},            // the first byte of the payload, Thumb
      {1, code + 1023u, true},         // its last
      {1, code + 0x100u, false},       // even: not Thumb
      {1, code + 1025u, false},        // past the payload
      {1, kSlot.address + 1u, false},  // in the header area
      {1, 0x0800'0101u, false},        // in the bootloader
  };
  for (const Case& c : cases) {
    auto img = good;
    vergence::boot::test::put_u32(img, image::kHeaderAreaBytes + 4 * c.word, c.value);
    ASSERT_EQ(image::stamp(img, kSlot, {1, 2, 3}, "x"), image::Check::ok);
    EXPECT_EQ(image::check_image(img, kSlot).check, image::Check::ok);  // no target: not checked
    EXPECT_EQ(image::check_image(img, target).check,
              c.ok ? image::Check::ok : image::Check::bad_vector_table)
        << "word " << c.word << " = 0x" << std::hex << c.value;
  }
}

TEST(Image, OversizeImageCannotBeStamped) {
  std::vector<std::uint8_t> big(image::kHeaderAreaBytes + kSlot.capacity, 0x11);
  EXPECT_EQ(image::stamp(big, kSlot, {}, "x"), image::Check::bad_size);
  std::vector<std::uint8_t> odd(image::kHeaderAreaBytes + 7, 0x11);
  EXPECT_EQ(image::stamp(odd, kSlot, {}, "x"), image::Check::bad_size);
  std::vector<std::uint8_t> empty(image::kHeaderAreaBytes, 0x11);
  EXPECT_EQ(image::stamp(empty, kSlot, {}, "x"), image::Check::truncated);
}

TEST(Image, EveryCheckHasAMessage) {
  for (int c = 0; c <= static_cast<int>(image::Check::bad_vector_table); ++c) {
    EXPECT_NE(image::to_string(static_cast<image::Check>(c)), "invalid image check code");
  }
}

}  // namespace
